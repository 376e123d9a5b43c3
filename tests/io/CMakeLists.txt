semslam_add_test(io_test
  SOURCES
    trajectory_io_test.cc
    image_io_test.cc
    ply_test.cc
    calibration_imu_test.cc
    colmap_table_test.cc
    segmentation_folder_test.cc
    label_map_test.cc
    bounded_parsing_test.cc
    table_regression_test.cc
    object_map_io_test.cc
  DEPS semslam::io semslam::io_image opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)

semslam_add_test(io_realdata_test
  SOURCES
    realdata_test.cc
    realdata_files_test.cc
  DEPS semslam::io
  LABELS realdata)

# Bounded reading of the mapping layer's raw map files (it has no reader test of its own here).
if(TARGET semslam::mapping)
  semslam_add_test(io_map_bounds_test SOURCES map_io_bounds_test.cc DEPS semslam::mapping)
endif()

# Bounded memory: hostile headers and a 20 MB file of `a` lines under `ulimit -v` (the tools'
# bound on a tiny input + 2x the file + 64 MiB) exit 2 naming the file, never a signal.
if(TARGET eval_ate AND TARGET eval_completeness AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_test(NAME io_bounded_memory
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/bounded_memory_test.sh $<TARGET_FILE:eval_ate>
                   $<TARGET_FILE:eval_completeness> ${CMAKE_CURRENT_BINARY_DIR}/bounded_memory)
  # no_sanitize: ASan reserves terabytes of virtual memory, so ulimit -v cannot hold under it.
  set_tests_properties(io_bounded_memory PROPERTIES LABELS "unit;no_sanitize")
  # ctest runs whatever binaries exist: build the tools with the tests.
  add_dependencies(io_test eval_ate eval_completeness)
endif()
