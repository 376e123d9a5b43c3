#include "semslam/objects/support.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "semslam/objects/object_map.h"

namespace semslam::objects {
namespace {

int64_t SupportBin(double z, double bin_m) { return static_cast<int64_t>(std::floor(z / bin_m)); }

// Whether world point p lies in the footprint of `box` (xy, its yaw).
bool SupportInFootprint(const OrientedBox3& box, const Eigen::Vector3d& p) {
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const Eigen::Vector2d d = p.head<2>() - box.center.head<2>();
  const double u = c * d.x() + s * d.y(), v = -s * d.x() + c * d.y();
  return std::abs(u) <= box.size.x() / 2 && std::abs(v) <= box.size.y() / 2;
}

}  // namespace

Status SupportOptions::Check() const {
  if (!(bin_m > 0)) return InvalidArgument(fmt::format("support bin_m must be > 0, got {}", bin_m));
  if (min_observed_frames < 1) return InvalidArgument("support min_observed_frames must be >= 1");
  if (!(max_gap_m > 0)) return InvalidArgument("support max_gap_m must be > 0");
  return Status::Ok();
}

void SupportHeight::Add(double z) {
  if (std::isfinite(z)) ++histogram_[static_cast<int64_t>(std::floor(z * 100))];
}

std::optional<double> SupportHeight::Height() const {
  if (histogram_.empty()) return std::nullopt;
  const auto best = std::max_element(histogram_.begin(), histogram_.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  return (static_cast<double>(best->first) + 0.5) / 100;
}

void AddSupportEvidence(const OrientedBox3& box, double lowest_z, const Camera& camera,
                        const Rigid3d& world_from_cam, const float* depth, const LabelImage& labels,
                        const LabelImage& instances, const std::vector<bool>& is_support, uint16_t own_instance,
                        const SupportOptions& o, SupportEvidence* evidence) {
  const double bottom = box.center.z() - box.size.z() / 2;
  if (!(lowest_z < bottom)) return;
  const Rigid3d cam_from_world = world_from_cam.Inverse();
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const Eigen::Vector2d ax(c, s), ay(-s, c);
  const double hl = box.size.x() / 4, hw = box.size.y() / 4;
  const std::array<Eigen::Vector2d, 5> columns = {
      box.center.head<2>(), box.center.head<2>() + hl * ax + hw * ay, box.center.head<2>() + hl * ax - hw * ay,
      box.center.head<2>() - hl * ax + hw * ay, box.center.head<2>() - hl * ax - hw * ay};
  const int w = labels.width(), h = labels.height();
  std::set<int64_t> observed;
  for (int64_t k = SupportBin(bottom, o.bin_m) - 1; k >= SupportBin(lowest_z, o.bin_m); --k) {
    const double z = (static_cast<double>(k) + 0.5) * o.bin_m;
    for (const Eigen::Vector2d& xy : columns) {
      int x = 0, y = 0;
      const DepthVerdict v =
          CheckPointAgainstDepth(cam_from_world * Eigen::Vector3d(xy.x(), xy.y(), z), camera, depth, w, h, &x, &y);
      bool seen = v == DepthVerdict::kThrough;  // free space
      if (v == DepthVerdict::kOnSurface) {
        const uint16_t label = labels.at(x, y), instance = instances.at(x, y);
        const bool support = label < is_support.size() && is_support[label];
        seen = !support && !(own_instance > 0 && instance == own_instance);
      }
      if (seen) {
        observed.insert(k);
        break;
      }
    }
  }
  for (int64_t k : observed) ++evidence->observed_frames[k];
}

std::optional<double> SupportHeightBelow(const OrientedBox3& box,
                                         const std::vector<const std::vector<Eigen::Vector3f>*>& others,
                                         std::optional<double> floor_z, const SupportOptions& o) {
  const double limit = box.center.z() - box.size.z() / 2 + o.bin_m;
  std::optional<double> best = floor_z;
  if (best && *best >= limit) best.reset();
  for (const auto* cloud : others)
    for (const Eigen::Vector3f& q : *cloud) {
      const Eigen::Vector3d p = q.cast<double>();
      if (p.z() >= limit || (best && p.z() <= *best)) continue;
      if (SupportInFootprint(box, p)) best = p.z();
    }
  return best;
}

OrientedBox3 ExtendToSupport(const OrientedBox3& box, double support_z, const SupportEvidence& e,
                             const SupportOptions& o) {
  const double bottom = box.center.z() - box.size.z() / 2, top = box.center.z() + box.size.z() / 2;
  if (!(support_z < bottom)) return box;
  // Bins strictly between the support and the bottom (the support's own bin holds its surface).
  for (auto it = e.observed_frames.lower_bound(SupportBin(support_z, o.bin_m) + 1);
       it != e.observed_frames.end() && it->first < SupportBin(bottom, o.bin_m); ++it)
    if (it->second >= o.min_observed_frames) return box;
  OrientedBox3 out = box;
  out.center.z() = (support_z + top) / 2;
  out.size.z() = top - support_z;
  return out;
}

}  // namespace semslam::objects
