# Reconstruction metrics (libs/eval reconstruction_*) and the eval_completeness tool.
if(NOT TARGET semslam::eval_reconstruction)
  return()
endif()
semslam_add_test(eval_reconstruction_parts_test SOURCES reconstruction_parts_test.cc DEPS semslam::eval_reconstruction)
semslam_add_test(eval_reconstruction_test SOURCES reconstruction_eval_test.cc DEPS semslam::eval_reconstruction)
semslam_add_test(eval_completeness_cli_test SOURCES eval_completeness_cli_test.cc
  DEPS semslam::io nlohmann_json::nlohmann_json)
add_dependencies(eval_completeness_cli_test eval_completeness)
if(TARGET view_scene_bundle)
  add_dependencies(eval_completeness_cli_test view_scene_bundle)
endif()
if(TARGET dataset AND TARGET fuse_tsdf)
  semslam_add_test(eval_labels_cli_test SOURCES eval_labels_cli_test.cc
    DEPS semslam::io nlohmann_json::nlohmann_json)
  add_dependencies(eval_labels_cli_test eval_completeness dataset fuse_tsdf)
endif()
semslam_add_test(eval_reconstruction_realdata_test SOURCES replica_realdata_test.cc
  DEPS semslam::eval_reconstruction semslam::io semslam::io_image nlohmann_json::nlohmann_json LABELS realdata)
add_dependencies(eval_reconstruction_realdata_test eval_completeness)
