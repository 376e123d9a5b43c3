// Fuzz target: the EuRoC/ASL layout's index and calibration files through datasets::OpenDataset
// (layout "euroc"): parts mav0/cam0/data.csv @@@@ mav0/cam0/sensor.yaml @@@@ mav0/imu0/data.csv
// @@@@ mav0/state_groundtruth_estimate0/data.csv (a missing part leaves its file out). No image
// exists, so nothing is decoded.
#include "fuzz_util.h"
#include "semslam/datasets/frame_source.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto parts = fuzz::SplitParts(data, size, 4);
  const auto dir = fuzz::FreshScratchFolder("euroc");
  const char* names[4] = {"mav0/cam0/data.csv", "mav0/cam0/sensor.yaml", "mav0/imu0/data.csv",
                          "mav0/state_groundtruth_estimate0/data.csv"};
  for (size_t i = 0; i < parts.size(); ++i) fuzz::WriteFile(dir / names[i], parts[i]);
  datasets::OpenOptions options;
  options.layout = "euroc";
  options.fail_on_error_diagnostics = (size % 2) == 0;
  auto source = datasets::OpenDataset(dir, options);
  fuzz::Report("OpenDataset", source);
  return 0;
}
