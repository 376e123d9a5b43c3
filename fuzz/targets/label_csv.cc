// Fuzz target: LabelSet::ParseCsv ("id,name,r,g,b"). A set that parses must survive its own
// writer: ParseCsv(ToCsv()) gives a set of the same size.
#include <string>

#include "fuzz_util.h"
#include "semslam/core/label_set.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto labels = LabelSet::ParseCsv(text, "labels.csv");
  fuzz::Report("ParseCsv", labels);
  if (!labels.ok()) return 0;
  auto again = LabelSet::ParseCsv(labels->ToCsv(), "labels.csv (rewritten)");
  SEMSLAM_FUZZ_CHECK(again.ok() && again->size() == labels->size());
  return 0;
}
