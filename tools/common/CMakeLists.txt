# Shared by every tool main: CLI parsing over --config, common flags, error reporting.
add_library(semslam_tool_common STATIC src/tool_common.cc src/compare_flags.cc)
target_include_directories(semslam_tool_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(semslam_tool_common PUBLIC semslam::core semslam::pipeline CLI11::CLI11)
semslam_set_warnings(semslam_tool_common)
