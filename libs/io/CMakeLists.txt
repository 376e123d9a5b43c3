# libs/io: file formats, in two targets so that trajectory and mesh I/O never link image codecs.
#   semslam::io        trajectories, PLY, result tables, calibration YAML / IMU CSV, COLMAP models.
#                      yaml-cpp and nlohmann_json stay inside the .cc files (PRIVATE); no OpenCV.
#   semslam::io_image  PNG/JPEG colour, grey, depth and label images (image_io.h) and the
#                      image-based codecs; OpenCV's imgcodecs (and through it GDAL, HDF5, ...) PRIVATE.
# Both share libs/io/include/semslam/io/; a target that includes image_io.h links semslam::io_image.
semslam_add_library(io
  SOURCES
    src/calibration_io.cc
    src/colmap_model.cc
    src/imu_io.cc
    src/label_map.cc
    src/object_map_io.cc
    src/ply.cc
    src/table.cc
    src/table_regression.cc
    src/trajectory_io.cc
    src/transform_io.cc
    src/yaml_file.cc
  PUBLIC_DEPS semslam::core
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)

set(SEMSLAM_IO_IMAGE_SOURCES src/image_io.cc)
set(SEMSLAM_IO_IMAGE_PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc)
# Image-based codecs join this target (segmentation folders: label PNGs + labels.csv).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/segmentation_folder.cc)
  list(APPEND SEMSLAM_IO_IMAGE_SOURCES src/segmentation_folder.cc)
  list(APPEND SEMSLAM_IO_IMAGE_PRIVATE_DEPS nlohmann_json::nlohmann_json)
endif()
semslam_add_library(io_image
  SOURCES ${SEMSLAM_IO_IMAGE_SOURCES}
  PUBLIC_DEPS semslam::io
  PRIVATE_DEPS ${SEMSLAM_IO_IMAGE_PRIVATE_DEPS})
