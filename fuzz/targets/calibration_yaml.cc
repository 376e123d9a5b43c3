// Fuzz target: the three calibration YAML readers (semslam's calibration.yaml, EuRoC camera and
// IMU sensor.yaml) on the same file.
#include "fuzz_util.h"
#include "semslam/io/calibration_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto path = fuzz::WriteScratchFile("calibration.yaml", data, size);
  fuzz::Report("ReadCalibrationYaml", io::ReadCalibrationYaml(path));
  fuzz::Report("ReadEurocCameraYaml", io::ReadEurocCameraYaml(path));
  fuzz::Report("ReadEurocImuYaml", io::ReadEurocImuYaml(path));
  return 0;
}
