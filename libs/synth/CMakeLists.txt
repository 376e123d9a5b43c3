# libs/synth: procedural scenes, CPU renderer, trajectories and IMU synthesis (docs/synth.md).
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
semslam_add_library(synth
  SOURCES
    src/scene.cc src/texture.cc src/renderer.cc src/spline.cc src/trajectory_gen.cc src/imu_synth.cc
    src/indoor_scene.cc src/terrain_scene.cc src/sensor_noise.cc src/synth.cc src/synth_objects.cc src/synth_options_json.cc
  PUBLIC_DEPS semslam::core
  PRIVATE_DEPS semslam::io semslam::io_image TBB::tbb nlohmann_json::nlohmann_json ${GeographicLib_LIBRARIES})
target_include_directories(semslam_synth PRIVATE ${GeographicLib_INCLUDE_DIRS})
