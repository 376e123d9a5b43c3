#include "semslam/vio/feature_depth.h"

#include "semslam/core/check.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace semslam::vio {

Status FeatureDepthOptions::Check() const {
  if (window_radius_px < 0 || window_radius_px > 5) return InvalidArgument("depth.window_radius_px must be in [0,5]");
  if (!(min_depth_m >= 0 && max_depth_m > min_depth_m)) return InvalidArgument("depth: need 0 <= min_depth_m < max_depth_m");
  if (!(min_valid_fraction > 0 && min_valid_fraction <= 1)) return InvalidArgument("depth.min_valid_fraction must be in (0,1]");
  if (edge_abs_m < 0 || edge_rel < 0) return InvalidArgument("depth.edge_abs_m / edge_rel must be >= 0");
  return Status::Ok();
}

Status DepthNoiseModel::Check() const {
  if (!(sigma0_m > 0)) return InvalidArgument("depth_noise.sigma0_m must be > 0");
  if (k_per_m < 0 || z0_m < 0) return InvalidArgument("depth_noise.k_per_m and z0_m must be >= 0");
  return Status::Ok();
}

std::optional<double> SampleFeatureDepth(const DepthImage& depth, const Eigen::Vector2d& uv,
                                         const FeatureDepthOptions& options) {
  if (depth.empty()) return std::nullopt;
  const int cx = static_cast<int>(std::lround(uv.x())), cy = static_cast<int>(std::lround(uv.y()));
  const int r = options.window_radius_px;
  SEMSLAM_CHECK_MSG(r >= 0 && r <= 5, "depth.window_radius_px outside [0,5]: options not Check()ed");
  float values[121];
  int n = 0, total = 0;
  for (int y = cy - r; y <= cy + r; ++y) {
    for (int x = cx - r; x <= cx + r; ++x) {
      ++total;
      if (!depth.Contains(x, y)) continue;
      const float z = depth.at(x, y);
      if (!std::isfinite(z) || z <= 0) continue;
      values[n++] = z;
    }
  }
  if (n == 0 || n < options.min_valid_fraction * total) return std::nullopt;
  std::sort(values, values + n);
  const double median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  if (values[n - 1] - values[0] > options.edge_abs_m + options.edge_rel * median) return std::nullopt;
  if (median < options.min_depth_m || median > options.max_depth_m) return std::nullopt;
  return median;
}

}  // namespace semslam::vio
