// bench_mvs --aloe DIR: mvs::RunPatchMatch on the Middlebury "Aloe" rectified pair (two views)
// against OpenCV StereoSGBM in the same run: bad-pixel rates against the ground-truth disparity
// (eval::ComputeDisparityMetrics), wall and CPU seconds. See bench_mvs_aloe.cc.
#pragma once

#include <string>

namespace semslam::bench {

// Prints the table; 0 on success, 2 when the pair or its truth cannot be read (message on stderr).
int RunAloeSection(const std::string& dir, int reps);

}  // namespace semslam::bench
