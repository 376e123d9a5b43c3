semslam_add_test(io_test
  SOURCES
    trajectory_io_test.cc
    image_io_test.cc
    ply_test.cc
    calibration_imu_test.cc
    colmap_table_test.cc
    segmentation_folder_test.cc
  DEPS semslam::io semslam::io_image opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)

semslam_add_test(io_realdata_test
  SOURCES
    realdata_test.cc
    realdata_files_test.cc
  DEPS semslam::io
  LABELS realdata)
