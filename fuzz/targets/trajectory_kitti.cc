// Fuzz target: io::ReadTrajectory (KITTI) on a poses file and, when the input has a second
// part, the times.txt beside it (parts: poses.txt @@@@ times.txt).
#include "fuzz_util.h"
#include "semslam/io/trajectory_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto parts = fuzz::SplitParts(data, size, 2);
  const auto dir = fuzz::FreshScratchFolder("kitti");
  fuzz::WriteFile(dir / "poses.txt", parts[0]);
  if (parts.size() > 1) fuzz::WriteFile(dir / "times.txt", parts[1]);
  io::TrajectoryReadOptions options;
  options.format = io::TrajectoryFormat::kKitti;
  auto trajectory = io::ReadTrajectory(dir / "poses.txt", options);
  fuzz::Report("ReadTrajectory", trajectory);
  if (trajectory.ok()) SEMSLAM_FUZZ_CHECK(trajectory->size() <= size);
  return 0;
}
