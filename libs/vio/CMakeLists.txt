# libs/vio: RGB-D odometry; IMU preintegration and the IMU factor (imu_preintegration.h; not yet in the
# window). FAST/Shi-Tomasi/ORB + KLT
# front-end, feature depth, keyframe selection, Ceres sliding-window back-end with Schur-complement
# marginalization, PnP tracking; loop closure (loop_closure.h: ORB vocabulary tree, keyframe database,
# PnP verification, Ceres pose graph). OpenCV and Ceres stay inside the .cc files (PRIVATE); the internal
# headers in src/ (window_factors.h, marginalization.h) use Ceres and are not installed.
set(SEMSLAM_VIO_SOURCES
  src/feature_tracker.cc
  src/rotation_prior.cc
  src/feature_depth.cc
  src/factors.cc
  src/imu_preintegration.cc
  src/imu_initialization.cc
  src/pose_estimator.cc
  src/window_factors.cc
  src/marginalization.cc
  src/sliding_window.cc
  src/odometry.cc
  src/depth_registration.cc
  src/vocabulary.cc
  src/loop_detector.cc
  src/pose_graph.cc)
set(SEMSLAM_VIO_PUBLIC_DEPS semslam::core)
set(SEMSLAM_VIO_PRIVATE_DEPS opencv_core opencv_imgproc opencv_features2d opencv_video opencv_calib3d Ceres::ceres)
# The dataset runner (RunVio) needs io + datasets; it is built when those layers exist.
if(TARGET semslam_datasets AND TARGET semslam_io)
  list(APPEND SEMSLAM_VIO_SOURCES src/vio_run.cc src/vocabulary_training.cc)
  list(APPEND SEMSLAM_VIO_PUBLIC_DEPS semslam::io semslam::datasets)
  list(APPEND SEMSLAM_VIO_PRIVATE_DEPS semslam::io_image)
endif()
semslam_add_library(vio
  SOURCES ${SEMSLAM_VIO_SOURCES}
  PUBLIC_DEPS ${SEMSLAM_VIO_PUBLIC_DEPS}
  PRIVATE_DEPS ${SEMSLAM_VIO_PRIVATE_DEPS})
# The vocabulary RunVio loads by default (configs/vio/vocabulary.bin; docs/tools/vio_run.md trains it).
target_compile_definitions(semslam_vio PRIVATE
  SEMSLAM_VIO_DEFAULT_VOCABULARY="${PROJECT_SOURCE_DIR}/configs/vio/vocabulary.bin")
