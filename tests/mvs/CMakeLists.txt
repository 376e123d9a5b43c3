if(TARGET semslam::mvs AND TARGET semslam::synth)
  set(mvs_test_sources patch_match_test.cc view_selection_test.cc fusion_test.cc georef_test.cc)
  set(mvs_test_deps semslam::mvs semslam::synth)
  if(TARGET semslam::mvs_pipeline AND TARGET mvs_depth AND TARGET dataset AND TARGET eval_completeness)
    list(APPEND mvs_test_sources mvs_depth_cli_test.cc)
    list(APPEND mvs_test_deps semslam::mvs_pipeline semslam::io_image nlohmann_json::nlohmann_json)
  endif()
  semslam_add_test(mvs_test SOURCES ${mvs_test_sources} DEPS ${mvs_test_deps})
  # The depth and disparity metrics of libs/eval alone (no tool to build first).
  if(TARGET semslam_eval_depth)
    semslam_add_test(eval_depth_metrics_test SOURCES depth_metrics_test.cc DEPS semslam_eval_depth)
  endif()
  # Two-view PatchMatch on the shared Middlebury Aloe pair beside StereoSGBM (skips without the data).
  if(TARGET semslam_eval_depth AND TARGET semslam::io_image)
    semslam_add_test(mvs_aloe_realdata_test
      SOURCES aloe_realdata_test.cc
      DEPS semslam::mvs semslam_eval_depth semslam::io_image opencv_core opencv_calib3d
      LABELS realdata)
  endif()
  foreach(tool mvs_depth dataset eval_completeness fuse_tsdf)
    if(TARGET ${tool})
      add_dependencies(mvs_test ${tool})
    endif()
  endforeach()
endif()
