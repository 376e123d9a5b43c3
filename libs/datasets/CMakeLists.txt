# libs/datasets: one FrameSource over every supported dataset layout (TUM RGB-D, ICL-NUIM,
# 7-Scenes/3DMatch, Replica, Redwood, EuRoC, ETH3D, semslam synth), plus `dataset` tool ops.
semslam_add_library(datasets
  SOURCES
    src/spec_common.cc
    src/spec_source.cc
    src/load_spec.cc
    src/tum_source.cc
    src/indexed_sources.cc
    src/calibrated_views.cc
    src/euroc_source.cc
    src/open_dataset.cc
    src/dataset_ops.cc
    src/frame_selection.cc
  PUBLIC_DEPS semslam::core
  PRIVATE_DEPS semslam::io semslam::io_image nlohmann_json::nlohmann_json)
# Two unity batches (SEMSLAM_UNITY): the dataset readers, and opening / checking / selecting frames.
# Only the second reaches io_image's OpenCV (spec_source.cc checks depth PNGs), and eval_ate, which
# reads ground truth through the readers, must not link OpenCV (CTest eval_ate_links_no_opencv).
semslam_unity_group(semslam_datasets readers spec_common load_spec tum_source indexed_sources euroc_source
                    calibrated_views)
semslam_unity_group(semslam_datasets frames spec_source open_dataset dataset_ops frame_selection)
