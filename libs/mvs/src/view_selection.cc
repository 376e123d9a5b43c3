#include "semslam/mvs/view_selection.h"

#include <algorithm>
#include <cmath>

namespace semslam::mvs {
namespace {

constexpr double kViewSelDegPerRad = 180.0 / M_PI;

double ViewSelMedian(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

bool ViewSelInImage(const Camera& camera, const Rigid3d& world_from_cam, const Eigen::Vector3d& p_world,
                    double* depth) {
  const Eigen::Vector3d p_cam = world_from_cam.Inverse() * p_world;
  const auto uv = camera.Project(p_cam);
  if (!uv) return false;
  if (depth) *depth = p_cam.z();
  return (*uv)(0) >= 0 && (*uv)(1) >= 0 && (*uv)(0) <= camera.width - 1 && (*uv)(1) <= camera.height - 1;
}

}  // namespace

Status ViewSelectionOptions::Check() const {
  if (!(min_baseline_ratio > 0 && min_baseline_ratio <= target_baseline_ratio &&
        target_baseline_ratio <= max_baseline_ratio))
    return InvalidArgument("view selection: expected 0 < min_baseline_ratio <= target_baseline_ratio <= "
                           "max_baseline_ratio");
  if (!(min_angle_deg >= 0 && min_angle_deg <= target_angle_deg && target_angle_deg <= max_angle_deg &&
        target_angle_deg > 0 && max_angle_deg < 180))
    return InvalidArgument("view selection: expected 0 <= min_angle_deg <= target_angle_deg <= max_angle_deg < 180");
  if (!(min_overlap >= 0 && min_overlap <= 1)) return InvalidArgument("view selection: min_overlap must be in [0, 1]");
  if (max_views < 1) return InvalidArgument("view selection: max_views must be at least 1");
  return Status::Ok();
}

std::vector<Eigen::Vector3d> ReferenceScenePoints(const Camera& camera, const Rigid3d& world_from_ref,
                                                  const std::vector<Eigen::Vector3d>& sparse_points, double depth_m) {
  std::vector<Eigen::Vector3d> seen;
  for (const Eigen::Vector3d& p : sparse_points)
    if (ViewSelInImage(camera, world_from_ref, p, nullptr)) seen.push_back(p);
  if (seen.size() >= 5) return seen;
  seen.clear();
  for (int j = 0; j < 5; ++j) {
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector2d uv((camera.width - 1) * (0.1 + 0.2 * i), (camera.height - 1) * (0.1 + 0.2 * j));
      if (const auto p = camera.Backproject(uv, depth_m)) seen.push_back(world_from_ref * *p);
    }
  }
  return seen;
}

ViewCandidate ScoreSourceView(const Camera& camera, const Rigid3d& world_from_ref, const Rigid3d& world_from_src,
                              const std::vector<Eigen::Vector3d>& scene_points) {
  ViewCandidate c;
  const Eigen::Vector3d c_ref = world_from_ref.translation, c_src = world_from_src.translation;
  c.baseline_m = (c_src - c_ref).norm();
  std::vector<double> depths, angles;
  size_t seen = 0;
  for (const Eigen::Vector3d& p : scene_points) {
    const Eigen::Vector3d p_ref = world_from_ref.Inverse() * p;
    if (p_ref.z() > 0) depths.push_back(p_ref.z());
    if (!ViewSelInImage(camera, world_from_src, p, nullptr)) continue;
    ++seen;
    const Eigen::Vector3d a = c_ref - p, b = c_src - p;
    const double cosang = a.dot(b) / std::max(1e-12, a.norm() * b.norm());
    angles.push_back(std::acos(std::clamp(cosang, -1.0, 1.0)) * kViewSelDegPerRad);
  }
  const double depth = ViewSelMedian(depths);
  c.baseline_ratio = depth > 0 ? c.baseline_m / depth : 0.0;
  c.angle_deg = ViewSelMedian(angles);
  c.overlap = scene_points.empty() ? 0.0 : static_cast<double>(seen) / static_cast<double>(scene_points.size());
  return c;
}

std::vector<ViewCandidate> SelectSourceViews(size_t reference, const std::vector<Rigid3d>& world_from_cam,
                                             const Camera& camera, const std::vector<Eigen::Vector3d>& scene_points,
                                             const ViewSelectionOptions& o) {
  std::vector<ViewCandidate> accepted;
  for (size_t j = 0; j < world_from_cam.size(); ++j) {
    if (j == reference) continue;
    ViewCandidate c = ScoreSourceView(camera, world_from_cam[reference], world_from_cam[j], scene_points);
    c.index = j;
    if (c.baseline_ratio < o.min_baseline_ratio || c.baseline_ratio > o.max_baseline_ratio) continue;
    if (c.angle_deg < o.min_angle_deg || c.angle_deg > o.max_angle_deg || c.overlap < o.min_overlap) continue;
    const double r = (c.baseline_ratio - o.target_baseline_ratio) / o.target_baseline_ratio;
    const double a = (c.angle_deg - o.target_angle_deg) / o.target_angle_deg;
    c.cost = r * r + a * a + (1.0 - c.overlap);
    accepted.push_back(c);
  }
  std::stable_sort(accepted.begin(), accepted.end(),
                   [](const ViewCandidate& x, const ViewCandidate& y) { return x.cost < y.cost; });
  if (accepted.size() > static_cast<size_t>(o.max_views)) accepted.resize(static_cast<size_t>(o.max_views));
  return accepted;
}

std::vector<size_t> SelectKeyframes(const std::vector<Rigid3d>& world_from_cam, double depth_m,
                                    double keyframe_baseline_ratio, double max_rotation_deg) {
  std::vector<size_t> keys;
  for (size_t i = 0; i < world_from_cam.size(); ++i) {
    if (keys.empty()) {
      keys.push_back(i);
      continue;
    }
    const Rigid3d& last = world_from_cam[keys.back()];
    const double ratio = TranslationDistance(last, world_from_cam[i]) / std::max(1e-9, depth_m);
    const Eigen::Vector3d z_last = last.rotation * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d z_now = world_from_cam[i].rotation * Eigen::Vector3d::UnitZ();
    const double turn = std::acos(std::clamp(z_last.dot(z_now), -1.0, 1.0)) * kViewSelDegPerRad;
    if (ratio >= keyframe_baseline_ratio || (max_rotation_deg > 0 && turn >= max_rotation_deg)) keys.push_back(i);
  }
  return keys;
}

}  // namespace semslam::mvs
