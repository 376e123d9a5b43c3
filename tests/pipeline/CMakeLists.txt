# Tests of libs/pipeline: options JSON round trips, --config loading, run.json.
if(NOT TARGET semslam_pipeline)
  return()
endif()
semslam_add_test(pipeline_test SOURCES config_test.cc options_json_test.cc staged_output_test.cc DEPS semslam::pipeline nlohmann_json::nlohmann_json
                  yaml-cpp)
target_include_directories(pipeline_test PRIVATE ${CMAKE_SOURCE_DIR}/libs/pipeline/src)
