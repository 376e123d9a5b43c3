# mvs_depth benchmark: seconds per keyframe of mvs::RunPatchMatch (TBB and one thread) beside
# OpenCV's StereoSGBM on a rectified pair of the same synthetic terrain, and the accuracy table
# over flying heights and relief beside 004's Table 1; --aloe DIR: two-view PatchMatch against StereoSGBM
# on the Middlebury Aloe pair (bad-pixel rates against its disparity truth).
if(NOT TARGET semslam::mvs OR NOT TARGET semslam::synth OR NOT TARGET semslam_eval_depth)
  message(STATUS "benchmarks/mvs: semslam::mvs / synth / eval_depth not built; skipped")
  return()
endif()
set(bench_mvs_sources bench_mvs.cc bench_mvs_aloe.cc)
set(bench_mvs_deps)
if(TARGET semslam::mvs_pipeline)
  list(APPEND bench_mvs_sources bench_mvs_posed.cc)
  list(APPEND bench_mvs_deps semslam::mvs_pipeline semslam::datasets)
endif()
add_executable(bench_mvs ${bench_mvs_sources})
if(TARGET semslam::mvs_pipeline)
  target_compile_definitions(bench_mvs PRIVATE BENCH_MVS_HAS_POSED=1)
endif()
target_link_libraries(bench_mvs PRIVATE ${bench_mvs_deps} semslam::mvs semslam::synth semslam_eval_depth semslam::io_image opencv_core opencv_calib3d
                      fmt::fmt)
semslam_set_warnings(bench_mvs)
