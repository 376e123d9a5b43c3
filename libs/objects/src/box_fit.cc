#include "semslam/objects/box_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace semslam::objects {
namespace {

double BoxFitCross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double BoxFitQuantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = static_cast<size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

double WrapHalfTurn(double angle) {
  double a = std::fmod(angle, M_PI);
  if (a <= -M_PI / 2) a += M_PI;
  if (a > M_PI / 2) a -= M_PI;
  return a;
}

std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> p) {
  std::vector<Eigen::Vector2d> chain;
  return ConvexHull2dInPlace(&p, &chain);
}

std::vector<Eigen::Vector2d> ConvexHull2dInPlace(std::vector<Eigen::Vector2d>* points,
                                                 std::vector<Eigen::Vector2d>* chain) {
  std::vector<Eigen::Vector2d>& p = *points;
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d>& hull = *chain;
  hull.resize(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && BoxFitCross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && BoxFitCross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  return std::vector<Eigen::Vector2d>(hull.begin(), hull.begin() + static_cast<std::ptrdiff_t>(k - 1));
}

void YawVotes::Add(double angle, double weight) {
  if (!std::isfinite(angle) || !(weight > 0)) return;
  double a = std::fmod(angle, M_PI / 2);
  if (a < 0) a += M_PI / 2;
  const int bin = std::clamp(static_cast<int>(a / (M_PI / 2) * 90), 0, 89);
  bins[static_cast<size_t>(bin)] += weight;
  total += weight;
}

void YawVotes::Merge(const YawVotes& other) {
  for (size_t i = 0; i < bins.size(); ++i) bins[i] += other.bins[i];
  total += other.total;
}

std::optional<double> YawVotes::Dominant() const {
  if (total < 20) return std::nullopt;
  const int peak = static_cast<int>(std::max_element(bins.begin(), bins.end()) - bins.begin());
  double held = 0, offset = 0;
  for (int d = -3; d <= 3; ++d) {
    const double v = bins[static_cast<size_t>((peak + d + 90) % 90)];
    held += v;
    offset += v * d;
  }
  if (held < 0.5 * total) return std::nullopt;
  const double a = (peak + 0.5 + offset / held) * (M_PI / 180);
  return a < 0 ? a + M_PI / 2 : std::fmod(a, M_PI / 2);
}

OrientedBox3 BoxFromFootprintHull(const std::vector<Eigen::Vector2d>& hull, double z0, double z1,
                                  const YawVotes* votes) {
  OrientedBox3 box;
  box.center.z() = (z0 + z1) / 2;
  box.size.z() = z1 - z0;
  if (hull.empty()) return box;
  // The rectangle of the hull along unit direction e: its area, centre, extents along e and normal.
  const auto rectangle = [&](const Eigen::Vector2d& e, Eigen::Vector2d* center, double* l, double* w) {
    const Eigen::Vector2d f(-e.y(), e.x());
    double u0 = std::numeric_limits<double>::infinity(), u1 = -u0, v0 = u0, v1 = -u0;
    for (const auto& q : hull) {
      const double u = q.dot(e), v = q.dot(f);
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    *center = e * (u0 + u1) / 2 + f * (v0 + v1) / 2;
    *l = u1 - u0, *w = v1 - v0;
  };
  Eigen::Vector2d best_center = hull.front();
  double best_yaw = 0, best_l = 0, best_w = 0;
  const std::optional<double> dominant = votes != nullptr ? votes->Dominant() : std::nullopt;
  if (dominant) {
    best_yaw = *dominant;
    rectangle(Eigen::Vector2d(std::cos(best_yaw), std::sin(best_yaw)), &best_center, &best_l, &best_w);
  } else {
    // Rotating calipers: the minimum-area rectangle has a side on a hull edge.
    double best_area = std::numeric_limits<double>::infinity();
    const size_t n = hull.size();
    for (size_t i = 0; i < std::max<size_t>(n, 1); ++i) {
      Eigen::Vector2d e = n >= 2 ? Eigen::Vector2d(hull[(i + 1) % n] - hull[i]) : Eigen::Vector2d(1, 0);
      if (e.norm() == 0) continue;
      e.normalize();
      Eigen::Vector2d c;
      double l = 0, w = 0;
      rectangle(e, &c, &l, &w);
      if (l * w < best_area - 1e-12) {
        best_area = l * w;
        best_center = c, best_l = l, best_w = w;
        best_yaw = std::atan2(e.y(), e.x());
      }
    }
  }
  if (best_w > best_l) {
    std::swap(best_l, best_w);
    best_yaw += M_PI / 2;
  }
  box.center.head<2>() = best_center;
  box.size.head<2>() = Eigen::Vector2d(best_l, best_w);
  box.yaw = WrapHalfTurn(best_yaw);
  return box;
}

OrientedBox3 FitGravityAlignedBox(const std::vector<Eigen::Vector3f>& points, const BoxFitOptions& options,
                                  const YawVotes* votes) {
  if (points.empty()) return OrientedBox3();
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> z;
  xy.reserve(points.size());
  z.reserve(points.size());
  for (const auto& p : points) {
    xy.emplace_back(p.x(), p.y());
    z.push_back(p.z());
  }
  return BoxFromFootprintHull(ConvexHull2d(std::move(xy)), BoxFitQuantile(z, options.z_low_quantile),
                              BoxFitQuantile(z, options.z_high_quantile), votes);
}

}  // namespace semslam::objects
