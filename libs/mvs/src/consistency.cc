#include "semslam/mvs/consistency.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace semslam::mvs {
namespace {

// The other view's depth at a sub-pixel position: bilinear where the 4 surrounding pixels all
// have depth within 1 % of each other (one surface), else the nearest pixel's (0: none).
float ConsistDepthAt(const DepthImage& depth, double u, double v) {
  const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
  if (x0 >= 0 && y0 >= 0 && x0 + 1 < depth.width() && y0 + 1 < depth.height()) {
    const float a = depth.at(x0, y0), b = depth.at(x0 + 1, y0), c = depth.at(x0, y0 + 1), d = depth.at(x0 + 1, y0 + 1);
    const float lo = std::min({a, b, c, d}), hi = std::max({a, b, c, d});
    if (lo > 0 && hi - lo <= 0.01f * lo) {
      const float fx = static_cast<float>(u - x0), fy = static_cast<float>(v - y0);
      return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
    }
  }
  const int x = static_cast<int>(std::lround(u)), y = static_cast<int>(std::lround(v));
  return depth.Contains(x, y) ? depth.at(x, y) : 0.0f;
}

// True when `other` agrees with reference depth d at pixel (x, y) (forward-backward reprojection).
bool ConsistAgrees(const PosedDepth& ref, const PosedDepth& other, const Rigid3d& other_from_ref,
                   const Rigid3d& ref_from_other, int x, int y, double d, const ConsistencyOptions& o) {
  const auto p_ref = ref.camera.Backproject(Eigen::Vector2d(x, y), d);
  if (!p_ref) return false;
  const auto uv = other.camera.Project(other_from_ref * *p_ref);
  if (!uv) return false;
  const float d_other = ConsistDepthAt(other.depth, (*uv)(0), (*uv)(1));
  if (!(d_other > 0)) return false;
  const auto p_other = other.camera.Backproject(*uv, d_other);
  if (!p_other) return false;
  const Eigen::Vector3d back = ref_from_other * *p_other;
  const auto uv_back = ref.camera.Project(back);
  if (!uv_back) return false;
  if ((*uv_back - Eigen::Vector2d(x, y)).norm() > o.max_reprojection_px) return false;
  return std::abs(back.z() - d) <= o.max_relative_depth_diff * d;
}

}  // namespace

Status ConsistencyOptions::Check() const {
  if (!(max_cost > 0)) return InvalidArgument("consistency: max_cost must be positive");
  if (!(max_reprojection_px > 0 && max_relative_depth_diff > 0))
    return InvalidArgument("consistency: max_reprojection_px and max_relative_depth_diff must be positive");
  if (min_consistent_views < 0) return InvalidArgument("consistency: min_consistent_views must be >= 0");
  return Status::Ok();
}

DepthImage ApplyCostLimit(const DepthImage& depth, const Image<float>& cost, double max_cost) {
  DepthImage out = depth;
  for (size_t i = 0; i < out.num_pixels(); ++i)
    if (!(cost.data()[i] <= max_cost)) out.data()[i] = 0.0f;
  return out;
}

DepthImage FilterGeometricConsistency(const PosedDepth& reference, const std::vector<PosedDepth>& others,
                                      const ConsistencyOptions& o) {
  DepthImage out(reference.depth.width(), reference.depth.height(), 1, 0.0f);
  std::vector<Rigid3d> other_from_ref, ref_from_other;
  for (const PosedDepth& p : others) {
    other_from_ref.push_back(p.world_from_cam.Inverse() * reference.world_from_cam);
    ref_from_other.push_back(other_from_ref.back().Inverse());
  }
  tbb::parallel_for(tbb::blocked_range<int>(0, out.height()), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int x = 0; x < out.width(); ++x) {
        const float d = reference.depth.at(x, y);
        if (!(d > 0)) continue;
        int agree = 0;
        for (size_t j = 0; j < others.size() && agree < o.min_consistent_views; ++j)
          agree += ConsistAgrees(reference, others[j], other_from_ref[j], ref_from_other[j], x, y, d, o) ? 1 : 0;
        if (agree >= o.min_consistent_views) out.at(x, y) = d;
      }
    }
  });
  return out;
}

}  // namespace semslam::mvs
