// Fuzz target: the 7-Scenes / 3DMatch layout through datasets::OpenDataset (layout "auto", so the
// 7scenes/3dmatch decision runs too): parts camera-intrinsics.txt @@@@ frame-000000.pose.txt
// @@@@ ... @@@@ frame-000003.pose.txt. Each frame gets an empty frame-XXXXXX.color.png (the
// reader lists frames by their colour files); decoding that fails at once, so the run stays fast.
#include <cstdio>

#include "fuzz_util.h"
#include "semslam/datasets/frame_source.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto parts = fuzz::SplitParts(data, size, 5);
  const auto dir = fuzz::FreshScratchFolder("seq-01");
  if (!parts[0].empty()) fuzz::WriteFile(dir / "camera-intrinsics.txt", parts[0]);
  for (size_t i = 1; i < parts.size() || i == 1; ++i) {
    char stem[64];
    std::snprintf(stem, sizeof(stem), "frame-%06zu", i - 1);
    fuzz::WriteFile(dir / (std::string(stem) + ".color.png"), "");
    if (i < parts.size()) fuzz::WriteFile(dir / (std::string(stem) + ".pose.txt"), parts[i]);
  }
  datasets::OpenOptions options;
  options.fail_on_error_diagnostics = (size % 2) == 0;
  auto source = datasets::OpenDataset(dir, options);
  fuzz::Report("OpenDataset", source);
  return 0;
}
