// Filtering of PatchMatch depth maps: the photometric cost limit, and geometric consistency by
// forward-backward reprojection: a reference pixel p with depth d is back-projected, projected into
// another view's depth map, that view's depth there (bilinear where the 4 pixels around hold one
// surface, within 1 % of each other; else the nearest pixel's) is back-projected and projected
// into the reference again at p'; the view agrees when |p - p'| <= max_reprojection_px and the
// depths differ by at most max_relative_depth_diff * d. A pixel is kept when at least
// min_consistent_views views agree.
#pragma once

#include <vector>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::mvs {

struct ConsistencyOptions {
  double max_cost = 0.5;               // photometric cost limit (1 - NCC)
  double max_reprojection_px = 1.0;
  double max_relative_depth_diff = 0.01;
  int min_consistent_views = 1;
  Status Check() const;
};

struct PosedDepth {
  DepthImage depth;
  Camera camera;
  Rigid3d world_from_cam;
};

// Depth 0 where cost > max_cost.
DepthImage ApplyCostLimit(const DepthImage& depth, const Image<float>& cost, double max_cost);

// Depth of `reference` kept where at least min_consistent_views of `others` agree (0 elsewhere).
DepthImage FilterGeometricConsistency(const PosedDepth& reference, const std::vector<PosedDepth>& others,
                                      const ConsistencyOptions& options);

}  // namespace semslam::mvs
