#include "semslam/core/box3.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace semslam {

namespace {

using Polygon2 = std::vector<Eigen::Vector2d>;

double Box3Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Sutherland-Hodgman: `subject` clipped by the half-plane left of the directed edge p -> q.
Polygon2 Box3ClipByEdge(const Polygon2& subject, const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
  Polygon2 out;
  const Eigen::Vector2d dir = q - p;
  const size_t n = subject.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& cur = subject[i];
    const Eigen::Vector2d& next = subject[(i + 1) % n];
    const double s_cur = Box3Cross(dir, cur - p);
    const double s_next = Box3Cross(dir, next - p);
    if (s_cur >= 0) out.push_back(cur);
    if ((s_cur >= 0) != (s_next >= 0)) {
      const double t = s_cur / (s_cur - s_next);
      out.push_back(cur + t * (next - cur));
    }
  }
  return out;
}

double Box3PolygonArea(const Polygon2& poly) {
  double twice = 0;
  for (size_t i = 0; i < poly.size(); ++i) twice += Box3Cross(poly[i], poly[(i + 1) % poly.size()]);
  return 0.5 * std::abs(twice);
}

}  // namespace

bool OrientedBox3::IsValid() const {
  return center.allFinite() && size.allFinite() && std::isfinite(yaw) && (size.array() >= 0).all();
}

std::array<Eigen::Vector2d, 4> OrientedBox3::FootprintCorners() const {
  const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d ay(-ax.y(), ax.x());
  const Eigen::Vector2d c = center.head<2>();
  const Eigen::Vector2d hx = 0.5 * size.x() * ax, hy = 0.5 * size.y() * ay;
  return {c - hx - hy, c + hx - hy, c + hx + hy, c - hx + hy};
}

std::array<Eigen::Vector3d, 8> OrientedBox3::Corners() const {
  const auto foot = FootprintCorners();
  std::array<Eigen::Vector3d, 8> corners;
  const double z0 = center.z() - 0.5 * size.z(), z1 = center.z() + 0.5 * size.z();
  for (int i = 0; i < 4; ++i) {
    corners[i] = Eigen::Vector3d(foot[i].x(), foot[i].y(), z0);
    corners[i + 4] = Eigen::Vector3d(foot[i].x(), foot[i].y(), z1);
  }
  return corners;
}

double FootprintIntersectionArea(const OrientedBox3& a, const OrientedBox3& b) {
  if (a.size.x() <= 0 || a.size.y() <= 0 || b.size.x() <= 0 || b.size.y() <= 0) return 0;
  const auto fa = a.FootprintCorners();
  const auto fb = b.FootprintCorners();
  Polygon2 poly(fa.begin(), fa.end());
  for (int i = 0; i < 4 && !poly.empty(); ++i) poly = Box3ClipByEdge(poly, fb[i], fb[(i + 1) % 4]);
  return poly.size() < 3 ? 0.0 : Box3PolygonArea(poly);
}

double IntersectionVolume(const OrientedBox3& a, const OrientedBox3& b) {
  const double z0 = std::max(a.center.z() - 0.5 * a.size.z(), b.center.z() - 0.5 * b.size.z());
  const double z1 = std::min(a.center.z() + 0.5 * a.size.z(), b.center.z() + 0.5 * b.size.z());
  if (z1 <= z0) return 0;
  return FootprintIntersectionArea(a, b) * (z1 - z0);
}

double BoxIoU(const OrientedBox3& a, const OrientedBox3& b) {
  const double inter = IntersectionVolume(a, b);
  const double uni = a.Volume() + b.Volume() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

double BoxYawError(double yaw_a, double yaw_b) {
  double d = std::fmod(std::abs(yaw_a - yaw_b), M_PI);
  return std::min(d, M_PI - d);
}

double LongAxisYaw(const OrientedBox3& box) { return box.size.x() >= box.size.y() ? box.yaw : box.yaw + 0.5 * M_PI; }

double BoxOrientationError(const OrientedBox3& a, const OrientedBox3& b) {
  return BoxYawError(LongAxisYaw(a), LongAxisYaw(b));
}

}  // namespace semslam
