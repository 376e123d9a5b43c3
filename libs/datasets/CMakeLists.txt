# libs/datasets: one FrameSource over every supported dataset layout (TUM RGB-D, ICL-NUIM,
# 7-Scenes/3DMatch, Replica, Redwood, EuRoC, ETH3D, semslam synth), plus `dataset` tool ops.
semslam_add_library(datasets
  SOURCES
    src/spec_common.cc
    src/spec_source.cc
    src/load_spec.cc
    src/tum_source.cc
    src/indexed_sources.cc
    src/euroc_source.cc
    src/open_dataset.cc
    src/dataset_ops.cc
    src/frame_selection.cc
  PUBLIC_DEPS semslam::core
  PRIVATE_DEPS semslam::io semslam::io_image nlohmann_json::nlohmann_json)
