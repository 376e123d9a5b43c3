// Fuzz target: the --config loader (YAML or JSON text read with the options' own JSON as the
// schema) through pipeline::OptionsFromJson. The first byte picks the options type (its value
// modulo 10, in the order below); the rest is the config text.
#include <string>

#include "fuzz_util.h"
#include "semslam/pipeline/options_codec.h"

namespace {

template <typename Options>
void Load(const std::string& text) {
  Options options;
  semslam::fuzz::Report("OptionsFromJson", semslam::pipeline::OptionsFromJson(text, &options));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 10) {
    case 0: Load<mapping::FuseTsdfOptions>(text); break;
    case 1: Load<segmentation::SegmentRunOptions>(text); break;
    case 2: Load<vio::VioRunOptions>(text); break;
    case 3: Load<eval::EvalAteOptions>(text); break;
    case 4: Load<eval::CompareOptions>(text); break;
    case 5: Load<eval::EvalCompletenessOptions>(text); break;
    case 6: Load<datasets::OpenOptions>(text); break;
    case 7: Load<datasets::SummaryOptions>(text); break;
    case 8: Load<datasets::ConvertOptions>(text); break;
    default: Load<synth::SynthOptions>(text); break;
  }
  return 0;
}
