if(NOT TARGET semslam_synth)
  return()
endif()
semslam_add_test(synth_test
  SOURCES render_test.cc mesh_render_test.cc imu_test.cc synth_output_test.cc sensor_noise_test.cc
  DEPS semslam::synth semslam::io semslam::io_image TBB::tbb nlohmann_json::nlohmann_json)
if(TARGET dataset)
  add_dependencies(synth_test dataset)
endif()
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
semslam_add_test(synth_geo_test
  SOURCES geo_reference_test.cc
  DEPS semslam::synth semslam::io nlohmann_json::nlohmann_json ${GeographicLib_LIBRARIES})
target_include_directories(synth_geo_test PRIVATE ${GeographicLib_INCLUDE_DIRS})
