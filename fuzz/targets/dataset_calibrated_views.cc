// Fuzz target: the calibrated-view layouts (images with cameras, no depth) through
// datasets::OpenDataset. SEMSLAM_FUZZ_LAYOUT picks the reader:
// - middlebury_mview: the input is <set>_par.txt ("<n>" then "name k11..k33 r11..r33 t1 t2 t3");
// - strecha: parts 0000.jpg.camera @@@@ 0001.jpg.camera @@@@ ... (4 at most).
// No image exists, so the run stops at the reader's checks and stays fast.
#include <cstdio>
#include <string>

#include "fuzz_util.h"
#include "semslam/datasets/frame_source.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const std::string layout = SEMSLAM_FUZZ_LAYOUT;
  const auto dir = fuzz::FreshScratchFolder("views");
  if (layout == "middlebury_mview") {
    fuzz::WriteFile(dir / "set_par.txt", std::string_view(reinterpret_cast<const char*>(data), size));
  } else {
    const auto parts = fuzz::SplitParts(data, size, 4);
    for (size_t i = 0; i < parts.size(); ++i) {
      char name[64];
      std::snprintf(name, sizeof(name), "%04zu.jpg.camera", i);
      fuzz::WriteFile(dir / name, parts[i]);
    }
  }
  datasets::OpenOptions options;
  options.layout = layout;
  options.fail_on_error_diagnostics = (size % 2) == 0;
  auto source = datasets::OpenDataset(dir, options);
  fuzz::Report("OpenDataset", source);
  return 0;
}
