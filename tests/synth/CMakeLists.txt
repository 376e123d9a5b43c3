if(NOT TARGET semslam_synth)
  return()
endif()
semslam_add_test(synth_test
  SOURCES render_test.cc mesh_render_test.cc imu_test.cc synth_output_test.cc sensor_noise_test.cc
  DEPS semslam::synth semslam::io semslam::io_image TBB::tbb nlohmann_json::nlohmann_json)
if(TARGET dataset)
  add_dependencies(synth_test dataset)
endif()
