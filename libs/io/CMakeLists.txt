# libs/io: file formats (trajectories, PLY, images, calibration, IMU CSV, COLMAP models, tables).
# OpenCV, yaml-cpp and nlohmann_json stay inside the .cc files (PRIVATE).
semslam_add_library(io
  SOURCES
    src/calibration_io.cc
    src/colmap_model.cc
    src/image_io.cc
    src/imu_io.cc
    src/ply.cc
    src/segmentation_folder.cc
    src/table.cc
    src/trajectory_io.cc
  PUBLIC_DEPS semslam::core
  PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc yaml-cpp nlohmann_json::nlohmann_json)
