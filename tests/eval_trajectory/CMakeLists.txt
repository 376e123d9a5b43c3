# Tests of libs/eval's trajectory metrics and of the eval_ate tool.
if(NOT TARGET semslam_eval_trajectory)
  return()
endif()
semslam_add_test(eval_association_test SOURCES association_test.cc DEPS semslam::eval_trajectory)
semslam_add_test(eval_alignment_test SOURCES alignment_test.cc DEPS semslam::eval_trajectory)
semslam_add_test(eval_trajectory_metrics_test SOURCES trajectory_metrics_test.cc DEPS semslam::eval_trajectory)
if(TARGET eval_ate)
  semslam_add_test(eval_ate_cli_test SOURCES eval_ate_cli_test.cc DEPS semslam::core nlohmann_json::nlohmann_json)
  add_dependencies(eval_ate_cli_test eval_ate)
  semslam_add_test(eval_ate_tum_equality_test SOURCES tum_equality_test.cc DEPS semslam::core nlohmann_json::nlohmann_json
                   LABELS realdata)
  add_dependencies(eval_ate_tum_equality_test eval_ate)
  # The outputs as docs/tools/eval_ate.md shows them; alignment.txt is read back with
  # eval::ReadTransformFile (eval_reconstruction), as eval_completeness --transform reads it.
  if(TARGET semslam_eval_reconstruction)
    semslam_add_test(eval_ate_outputs_test SOURCES eval_ate_outputs_test.cc
                     DEPS semslam::eval semslam::io nlohmann_json::nlohmann_json)
    add_dependencies(eval_ate_outputs_test eval_ate)
  endif()
endif()
