#include "semslam/pipeline/options_codec.h"

#include "config_loader.h"
#include "options_json.h"

namespace semslam::pipeline {
namespace {

template <typename Options>
std::string ToJsonText(const Options& options) {
  const nlohmann::json j = options;
  return j.dump();
}

}  // namespace

#define SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(Type)                                                           \
  std::string OptionsToJson(const Type& options) { return ToJsonText(options); }                             \
  Status OptionsFromJson(const std::string& json_text, Type* options) { return LoadConfigText(json_text, "options JSON", options); } \
  Status LoadConfig(const std::filesystem::path& file, Type* options) { return LoadConfigInto(file, options); }

SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(mapping::FuseTsdfOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(segmentation::SegmentRunOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(vio::VioRunOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(eval::EvalAteOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(eval::CompareOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(eval::EvalCompletenessOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(datasets::OpenOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(datasets::SummaryOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(datasets::ConvertOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(synth::SynthOptions)

}  // namespace semslam::pipeline
