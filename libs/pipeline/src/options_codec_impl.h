// The OptionsToJson / OptionsFromJson / LoadConfig definitions of options_codec.h, one file per
// library (options_codec_<lib>.cc), so that a tool links only the JSON definitions of its own
// options (eval_ate pulls no mapping, segmentation or image code). Private to libs/pipeline.
#pragma once

#include "config_loader.h"
#include "options_json.h"
#include "semslam/pipeline/options_codec.h"

namespace semslam::pipeline::internal {

template <typename Options>
std::string ToJsonText(const Options& options) {
  const nlohmann::json j = options;
  return j.dump();
}

}  // namespace semslam::pipeline::internal

#define SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(Type)                                                   \
  std::string OptionsToJson(const Type& options) { return internal::ToJsonText(options); }          \
  Status OptionsFromJson(const std::string& json_text, Type* options) {                              \
    return LoadConfigText(json_text, "options JSON", options);                                       \
  }                                                                                                  \
  Status LoadConfig(const std::filesystem::path& file, Type* options) { return LoadConfigInto(file, options); }
