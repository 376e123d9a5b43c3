# libs/pipeline: one RunXTool() per tool (open inputs through the codecs, call the stages, write
# outputs + run.json), the one run.json writer, --config loading and the one to/from-JSON
# definition per Options / Summary struct. nlohmann-json and yaml-cpp stay in its .cc files.
semslam_add_library(pipeline
  SOURCES
    src/config_loader.cc
    src/options_codec_datasets.cc
    src/options_codec_eval.cc
    src/options_codec_mapping.cc
    src/options_codec_mvs.cc
    src/options_codec_segmentation.cc
    src/options_codec_synth.cc
    src/options_codec_vio.cc
    src/options_json.cc
    src/options_json_datasets.cc
    src/options_json_eval.cc
    src/options_json_mapping.cc
    src/options_json_mvs.cc
    src/options_json_segmentation.cc
    src/options_json_synth.cc
    src/options_json_vio.cc
    src/run_record.cc
    src/staged_output.cc
    src/dataset_tool.cc
    src/eval_ate_tool.cc
    src/eval_completeness_tool.cc
    src/fuse_tsdf_tool.cc
    src/mvs_depth_tool.cc
    src/segment_tool.cc
    src/vio_tool.cc
  PUBLIC_DEPS semslam::core semslam::io semslam::datasets semslam::synth semslam::mapping_pipeline semslam::mvs_pipeline semslam::segmentation
              semslam::vio semslam::eval_trajectory semslam::eval_reconstruction semslam::io_image
  PRIVATE_DEPS nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(semslam_pipeline PRIVATE SEMSLAM_VERSION="${PROJECT_VERSION}")
