# mvs_depth benchmark: seconds per keyframe of mvs::RunPatchMatch (TBB and one thread) beside
# OpenCV's StereoSGBM on a rectified pair of the same synthetic terrain, and the accuracy table
# over flying heights and relief beside 004's Table 1.
if(NOT TARGET semslam::mvs OR NOT TARGET semslam::synth OR NOT TARGET semslam_eval_depth)
  message(STATUS "benchmarks/mvs: semslam::mvs / synth / eval_depth not built; skipped")
  return()
endif()
add_executable(bench_mvs bench_mvs.cc)
target_link_libraries(bench_mvs PRIVATE semslam::mvs semslam::synth semslam_eval_depth opencv_core opencv_calib3d
                      fmt::fmt)
semslam_set_warnings(bench_mvs)
