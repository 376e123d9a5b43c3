# libs/segmentation: segmenters and detectors behind one interface (OpenCV dnn), output decoders,
# the geometric structure labeller (floor / wall / ceiling from depth), the indoor label merge,
# instance masks from depth, label refinement and RunSegment (the `segment` tool's library call).
# OpenCV and yaml-cpp stay inside the .cc files (PRIVATE).
set(SEMSLAM_SEGMENTATION_SOURCES
  src/model_config.cc
  src/decoders.cc
  src/model.cc
  src/structure_labeller.cc
  src/indoor_merge.cc
  src/refinement.cc
  src/segment_run.cc
)
semslam_add_library(segmentation
  SOURCES ${SEMSLAM_SEGMENTATION_SOURCES}
  PUBLIC_DEPS semslam::core
  PRIVATE_DEPS semslam::io semslam::io_image semslam::datasets opencv_core opencv_imgproc opencv_dnn yaml-cpp
               nlohmann_json::nlohmann_json)
target_compile_definitions(semslam_segmentation PRIVATE SEMSLAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
