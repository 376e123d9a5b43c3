// Fuzz target: io::ReadImuCsv on one EuRoC-style IMU CSV file.
#include "fuzz_util.h"
#include "semslam/io/imu_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto path = fuzz::WriteScratchFile("data.csv", data, size);
  auto samples = io::ReadImuCsv(path);
  fuzz::Report("ReadImuCsv", samples);
  if (samples.ok()) SEMSLAM_FUZZ_CHECK(samples->size() <= size);
  return 0;
}
