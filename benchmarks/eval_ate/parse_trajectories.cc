// parse_trajectories: the floor under eval_ate's whole-process time. Reads trajectory files the
// way eval_ate reads --gt/--est (io::ReadTrajectory, format detected, equal stamps: the later
// line kept, like --duplicate_stamps last) and prints the pose count of each; nothing else. It
// links semslam::io only, so its start-up is process start plus libstdc++/spdlog/fmt.
//
//   parse_trajectories FILE...     exit 0 when every file parsed, 2 otherwise
#include <cstdio>

#include "semslam/core/logging.h"
#include "semslam/io/trajectory_io.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE...\n", argv[0]);
    return 2;
  }
  (void)semslam::SetLogLevel("warn");  // as eval_ate --quiet: warnings (duplicated stamps) still print
  semslam::io::TrajectoryReadOptions o;
  o.duplicate_stamps = semslam::io::DuplicateStamps::kKeepLast;
  int rc = 0;
  for (int i = 1; i < argc; ++i) {
    auto t = semslam::io::ReadTrajectory(argv[i], o);
    if (!t.ok()) {
      std::fprintf(stderr, "%s\n", t.status().message().c_str());
      rc = 2;
      continue;
    }
    std::printf("%s: %zu poses\n", argv[i], t->size());
  }
  return rc;
}
