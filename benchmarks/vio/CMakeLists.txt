# Front-end speed: FAST + KLT (CDSFusion) vs Shi-Tomasi + KLT (VINS-Mono original) on the same
# frames in one run, plus the whole odometry (front-end + tracking + back-end) per frame.
if(TARGET semslam_vio AND TARGET semslam_datasets)
  add_executable(vio_frontend_benchmark frontend_benchmark.cc)
  target_link_libraries(vio_frontend_benchmark PRIVATE semslam::vio semslam::datasets opencv_core)
  target_compile_definitions(vio_frontend_benchmark PRIVATE
    SEMSLAM_BENCH_DEFAULT_DATA="${CMAKE_SOURCE_DIR}/../shared/data/7scenes_redkitchen")
  semslam_set_warnings(vio_frontend_benchmark)
endif()
# Loop-closure query time with 1,000 keyframes (inverted index vs a linear scan) and vocabulary load time.
if(TARGET semslam_vio AND TARGET semslam_datasets)
  add_executable(vio_loop_query_benchmark loop_query_benchmark.cc)
  target_link_libraries(vio_loop_query_benchmark PRIVATE semslam::vio semslam::datasets opencv_core)
  target_compile_definitions(vio_loop_query_benchmark PRIVATE
    SEMSLAM_BENCH_DEFAULT_DATA="${CMAKE_SOURCE_DIR}/../shared/data/7scenes_redkitchen")
  semslam_set_warnings(vio_loop_query_benchmark)
endif()
