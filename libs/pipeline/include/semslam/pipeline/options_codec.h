// The options of every tool as JSON: one definition per Options struct (libs/pipeline/src/
// options_json*.cc), used for run.json's "options", for --config files and for tests.
//   OptionsToJson(o)          the resolved options as a JSON object (keys = C++ field names)
//   OptionsFromJson(text, &o) strict: unknown keys and wrong types are errors; absent keys keep o's values
//   LoadConfig(file, &o)      the same from a YAML or JSON file (errors name file, line and key)
// A run.json's "options" object is a valid --config for the same tool.
#pragma once

#include <filesystem>
#include <string>

#include "semslam/core/status.h"
#include "semslam/datasets/dataset_ops.h"
#include "semslam/eval/object_eval.h"
#include "semslam/eval/reconstruction_eval.h"
#include "semslam/eval/trajectory_report.h"
#include "semslam/mapping/fuse_tsdf.h"
#include "semslam/mvs/mvs_depth.h"
#include "semslam/segmentation/segment_run.h"
#include "semslam/synth/synth.h"
#include "semslam/vio/vio_run.h"

namespace semslam::pipeline {

#define SEMSLAM_PIPELINE_OPTIONS_CODEC(Type)                              \
  std::string OptionsToJson(const Type& options);                          \
  Status OptionsFromJson(const std::string& json_text, Type* options);     \
  Status LoadConfig(const std::filesystem::path& file, Type* options);

SEMSLAM_PIPELINE_OPTIONS_CODEC(mapping::FuseTsdfOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC(mvs::MvsDepthOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC(segmentation::SegmentRunOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC(vio::VioRunOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC(eval::EvalAteOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC(eval::CompareOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC(eval::EvalCompletenessOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC(eval::EvalObjectsOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC(datasets::OpenOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC(datasets::SummaryOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC(datasets::ConvertOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC(synth::SynthOptions)

#undef SEMSLAM_PIPELINE_OPTIONS_CODEC

}  // namespace semslam::pipeline
