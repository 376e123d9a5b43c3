#include "semslam/mvs/search_domain.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace semslam::mvs {

DepthDomain GlobalDomain(int width, int height, double min_depth_m, double max_depth_m) {
  DepthDomain d;
  d.min_depth = Image<float>(width, height, 1, static_cast<float>(min_depth_m));
  d.max_depth = Image<float>(width, height, 1, static_cast<float>(max_depth_m));
  return d;
}

Expected<PlaneFit> FitPlaneRansac(const std::vector<Eigen::Vector3d>& points, const PlaneRansacOptions& o) {
  if (points.size() < 3)
    return Status(StatusCode::kFailedPrecondition,
                  "plane fit: needs at least 3 points, got " + std::to_string(points.size()));
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<size_t> pick(0, points.size() - 1);
  PlaneFit best;
  bool found = false;
  for (int it = 0; it < o.iterations; ++it) {
    const Eigen::Vector3d& a = points[pick(rng)];
    const Eigen::Vector3d& b = points[pick(rng)];
    const Eigen::Vector3d& c = points[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    const double off = n.dot(a);
    size_t inl = 0;
    for (const Eigen::Vector3d& p : points) inl += std::abs(n.dot(p) - off) <= o.inlier_threshold_m ? 1 : 0;
    if (!found || inl > best.inliers) {
      best.normal = n;
      best.offset = off;
      best.inliers = inl;
      found = true;
    }
  }
  if (!found) return Status(StatusCode::kFailedPrecondition, "plane fit: every sample of 3 points was degenerate");
  // Least-squares refit on the inliers (centroid + smallest eigenvector).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  size_t n_in = 0;
  for (const Eigen::Vector3d& p : points)
    if (std::abs(best.normal.dot(p) - best.offset) <= o.inlier_threshold_m) mean += p, ++n_in;
  if (n_in >= 3) {
    mean /= static_cast<double>(n_in);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& p : points)
      if (std::abs(best.normal.dot(p) - best.offset) <= o.inlier_threshold_m) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    Eigen::Vector3d n = es.eigenvectors().col(0);
    if (n.dot(best.normal) < 0) n = -n;
    best.normal = n.normalized();
    best.offset = best.normal.dot(mean);
  }
  std::vector<double> res;
  res.reserve(points.size());
  for (const Eigen::Vector3d& p : points) res.push_back(best.normal.dot(p) - best.offset);
  std::sort(res.begin(), res.end());
  const auto at = [&](double q) {
    return res[std::min(res.size() - 1, static_cast<size_t>(std::floor(q * static_cast<double>(res.size() - 1))))];
  };
  best.residual_low = at(o.quantile);
  best.residual_high = at(1.0 - o.quantile);
  best.points = points.size();
  return best;
}

DepthDomain DomainFromPlane(const Camera& camera, const Rigid3d& world_from_cam, const PlaneFit& plane,
                            double min_depth_m, double max_depth_m, const SearchDomainOptions& o) {
  DepthDomain d = GlobalDomain(camera.width, camera.height, min_depth_m, max_depth_m);
  double lo = plane.residual_low, hi = plane.residual_high;
  const double width = std::max(hi - lo, o.min_band_m);
  const double mid = 0.5 * (lo + hi);
  lo = mid - 0.5 * width * (1.0 + 2.0 * o.margin_ratio);
  hi = mid + 0.5 * width * (1.0 + 2.0 * o.margin_ratio);
  const Eigen::Vector3d centre = world_from_cam.translation;
  const double n_c = plane.normal.dot(centre) - plane.offset;
  const Eigen::Matrix3d r = world_from_cam.rotation.toRotationMatrix();
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const auto ray = camera.Unproject(Eigen::Vector2d(x, y));  // z = 1
      if (!ray) continue;
      const double n_r = plane.normal.dot(r * *ray);
      if (std::abs(n_r) < 1e-6) continue;
      // signed distance at depth t: n_c + t * n_r = s  ->  t = (s - n_c) / n_r
      const double t1 = (lo - n_c) / n_r, t2 = (hi - n_c) / n_r;
      const double a = std::max(min_depth_m, std::min(t1, t2)), b = std::min(max_depth_m, std::max(t1, t2));
      if (!(a < b)) continue;  // band behind the camera or outside the global range: keep the global interval
      d.min_depth.at(x, y) = static_cast<float>(a);
      d.max_depth.at(x, y) = static_cast<float>(b);
    }
  }
  return d;
}

std::vector<Eigen::Vector3d> PointsFromDepth(const DepthImage& depth, const Camera& camera,
                                             const Rigid3d& world_from_cam, int stride) {
  std::vector<Eigen::Vector3d> pts;
  const int s = std::max(1, stride);
  for (int y = 0; y < depth.height(); y += s)
    for (int x = 0; x < depth.width(); x += s) {
      const float z = depth.at(x, y);
      if (!(z > 0)) continue;
      if (const auto p = camera.Backproject(Eigen::Vector2d(x, y), z)) pts.push_back(world_from_cam * *p);
    }
  return pts;
}

}  // namespace semslam::mvs
