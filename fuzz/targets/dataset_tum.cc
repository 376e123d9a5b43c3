// Fuzz target: the TUM RGB-D layout's index files through datasets::OpenDataset (layout "tum"):
// parts rgb.txt @@@@ depth.txt @@@@ groundtruth.txt @@@@ accelerometer.txt (a missing part
// leaves its file out). No image exists, so OpenDataset runs the index parsing, the rgb/depth
// association, the ground-truth and IMU checks and fails on the missing frames without decoding.
#include "fuzz_util.h"
#include "semslam/datasets/frame_source.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto parts = fuzz::SplitParts(data, size, 4);
  const auto dir = fuzz::FreshScratchFolder("tum");
  const char* names[4] = {"rgb.txt", "depth.txt", "groundtruth.txt", "accelerometer.txt"};
  for (size_t i = 0; i < parts.size(); ++i) fuzz::WriteFile(dir / names[i], parts[i]);
  datasets::OpenOptions options;
  options.layout = "tum";
  options.fail_on_error_diagnostics = (size % 2) == 0;
  auto source = datasets::OpenDataset(dir, options);
  fuzz::Report("OpenDataset", source);
  return 0;
}
