semslam_add_test(core_test
  SOURCES
    status_test.cc
    alignment_test.cc
    geometry_test.cc
    camera_test.cc
    trajectory_test.cc
    image_labels_files_test.cc
    number_parsing_test.cc
    box3_test.cc
  DEPS semslam::core)
