# Tests of libs/vio and the vio_run tool. Unit tests render their own scenes (test_scene.h).
if(NOT TARGET semslam_vio)
  return()
endif()
semslam_add_test(vio_factors_test SOURCES factors_test.cc DEPS semslam::vio)
# The marginalization test reads the internal (Ceres) headers of libs/vio/src.
semslam_add_test(vio_marginalization_test SOURCES marginalization_test.cc DEPS semslam::vio Ceres::ceres)
target_include_directories(vio_marginalization_test PRIVATE ${PROJECT_SOURCE_DIR}/libs/vio/src)
semslam_add_test(vio_frontend_test SOURCES frontend_test.cc DEPS semslam::vio)
if(TARGET semslam_eval_trajectory)
  semslam_add_test(vio_odometry_test SOURCES odometry_test.cc DEPS semslam::vio semslam::eval_trajectory)
endif()
if(TARGET semslam_eval_trajectory AND TARGET vio_run)
  semslam_add_test(vio_run_test SOURCES vio_run_test.cc DEPS semslam::vio semslam::eval_trajectory semslam::io semslam::io_image nlohmann_json::nlohmann_json)
  add_dependencies(vio_run_test vio_run)
endif()
if(TARGET semslam_eval_trajectory AND TARGET semslam_synth)
  semslam_add_test(vio_synth_test SOURCES synth_sequence_test.cc DEPS semslam::vio semslam::synth semslam::eval_trajectory semslam::io)
endif()
# IMU preintegration and the IMU factor against the synthetic generator's exact IMU (libs/synth
# spline); reads the internal Ceres header window_factors.h for the factor's cost function.
if(TARGET semslam_synth)
  semslam_add_test(vio_imu_test SOURCES imu_test.cc DEPS semslam::vio semslam::synth Ceres::ceres)
  target_include_directories(vio_imu_test PRIVATE ${PROJECT_SOURCE_DIR}/libs/vio/src)
endif()
# VIO against VO on a short synthetic RGB-D + IMU sequence (160x120), with a dark stretch.
if(TARGET semslam_eval_trajectory AND TARGET semslam_synth)
  semslam_add_test(vio_inertial_test SOURCES inertial_sequence_test.cc DEPS semslam::vio semslam::synth semslam::eval_trajectory semslam::io semslam::io_image)
endif()
# Loop closure: vocabulary I/O, database retrieval and loop detection on rendered views (the
# shipped configs/vio/vocabulary.bin), the pose graph on a drifting chain.
semslam_add_test(vio_loop_closure_test SOURCES loop_closure_test.cc DEPS semslam::vio)
# RGB-D odometry through a fast blurred turn (the generator's fast-rotation segment), 160x120.
if(TARGET semslam_eval_trajectory AND TARGET semslam_synth)
  semslam_add_test(vio_fast_rotation_test SOURCES fast_rotation_sequence_test.cc DEPS semslam::vio semslam::synth semslam::eval_trajectory semslam::io)
endif()
# The keyframe fallback before a re-initialization: a sudden 30 deg turn in the rendered room, 320x240.
if(TARGET semslam_eval_trajectory)
  semslam_add_test(vio_keyframe_fallback_test SOURCES keyframe_fallback_test.cc DEPS semslam::vio semslam::eval_trajectory)
endif()
