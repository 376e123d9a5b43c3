if(NOT TARGET semslam_synth)
  return()
endif()
semslam_add_test(synth_test
  SOURCES render_test.cc mesh_render_test.cc imu_test.cc synth_output_test.cc sensor_noise_test.cc
          render_mesh_png_cli_test.cc synth_objects_test.cc fast_rotation_test.cc
  DEPS semslam::synth semslam::io semslam::io_image TBB::tbb nlohmann_json::nlohmann_json)
if(TARGET dataset)
  add_dependencies(synth_test dataset)
endif()
# benchmarks/fuse_tsdf/render_mesh_png (defined later; its tests skip when benchmarks are off).
if(SEMSLAM_BUILD_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/benchmarks/fuse_tsdf/CMakeLists.txt)
  add_dependencies(synth_test render_mesh_png)
endif()
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
semslam_add_test(synth_geo_test
  SOURCES geo_reference_test.cc
  DEPS semslam::synth semslam::io nlohmann_json::nlohmann_json ${GeographicLib_LIBRARIES})
target_include_directories(synth_geo_test PRIVATE ${GeographicLib_INCLUDE_DIRS})
