// Fuzz target: io::ReadTrajectory (pose per frame) on a folder of up to four pose files
// (parts: frame-000000.pose.txt @@@@ frame-000001.pose.txt @@@@ ...; 7-Scenes / 3DMatch 4x4
// camera-to-world matrices). An empty part leaves its frame out.
#include <cstdio>

#include "fuzz_util.h"
#include "semslam/io/trajectory_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto parts = fuzz::SplitParts(data, size, 4);
  const auto dir = fuzz::FreshScratchFolder("poses");
  for (size_t i = 0; i < parts.size(); ++i) {
    if (parts[i].empty()) continue;
    char name[64];
    std::snprintf(name, sizeof(name), "frame-%06zu.pose.txt", i);
    fuzz::WriteFile(dir / name, parts[i]);
  }
  io::TrajectoryReadOptions options;
  options.format = io::TrajectoryFormat::kPosePerFrame;
  auto trajectory = io::ReadTrajectory(dir, options);
  fuzz::Report("ReadTrajectory", trajectory);
  if (trajectory.ok()) SEMSLAM_FUZZ_CHECK(trajectory->size() <= parts.size());
  return 0;
}
