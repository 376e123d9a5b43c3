// bench_mvs --posed DATASET: mvs::RunMvsDepth on a posed RGB-D dataset (its colour images and
// ground-truth poses), its filtered keyframe depth maps scored against the dataset's depth at
// 1 %, 5 % and 10 % (eval::ComputeDepthMetrics). See bench_mvs_posed.cc.
#pragma once

#include <cstddef>
#include <string>

namespace semslam::bench {

struct PosedBenchArgs {
  std::string dataset;
  double min_depth_m = 0, max_depth_m = 0;  // 0: MvsDepthOptions' defaults
  size_t first_frame = 0, stride = 1, max_frames = 0;
  double min_baseline_ratio = 0, min_angle_deg = 0;  // > 0: mvs_depth's views.* of the same name
  std::string out;  // non-empty: keep mvs_depth's outputs there, with fused.ply (else a scratch folder, no fusion)
};

// Prints the table; 0 on success, 2 when the run fails (message on stderr).
int RunPosedSection(const PosedBenchArgs& args);

}  // namespace semslam::bench
