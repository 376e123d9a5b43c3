#include "semslam/core/box3.h"

#include <cmath>

#include <gtest/gtest.h>

namespace semslam {
namespace {

OrientedBox3 MakeBox(Eigen::Vector3d center, Eigen::Vector3d size, double yaw) {
  OrientedBox3 b;
  b.center = center;
  b.size = size;
  b.yaw = yaw;
  return b;
}

// Fraction of a fine grid of points inside both boxes, times the grid cell volume: an
// independent estimate of the intersection volume.
double GridIntersectionVolume(const OrientedBox3& a, const OrientedBox3& b) {
  auto inside = [](const OrientedBox3& box, const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - box.center;
    const double u = std::cos(box.yaw) * d.x() + std::sin(box.yaw) * d.y();
    const double v = -std::sin(box.yaw) * d.x() + std::cos(box.yaw) * d.y();
    return std::abs(u) <= 0.5 * box.size.x() && std::abs(v) <= 0.5 * box.size.y() && std::abs(d.z()) <= 0.5 * box.size.z();
  };
  const int n = 200;
  const double lo = -2, step = 4.0 / n;
  size_t count = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < 20; ++k) {
        const Eigen::Vector3d p(lo + (i + 0.5) * step, lo + (j + 0.5) * step, (k + 0.5) / 20.0);
        count += inside(a, p) && inside(b, p);
      }
  return count * step * step * (1.0 / 20.0);
}

TEST(Box3, IdenticalBoxesHaveIoUOne) {
  const auto a = MakeBox({1, 2, 0.5}, {0.6, 0.4, 1.0}, 0.3);
  EXPECT_NEAR(BoxIoU(a, a), 1.0, 1e-12);
}

TEST(Box3, AxisAlignedHalfOverlap) {
  const auto a = MakeBox({0, 0, 0.5}, {1, 1, 1}, 0);
  const auto b = MakeBox({0.5, 0, 0.5}, {1, 1, 1}, 0);
  EXPECT_NEAR(IntersectionVolume(a, b), 0.5, 1e-12);
  EXPECT_NEAR(BoxIoU(a, b), 0.5 / 1.5, 1e-12);
}

TEST(Box3, QuarterTurnOfASquareIsTheSameFootprint) {
  const auto a = MakeBox({0, 0, 0.5}, {1, 1, 1}, 0);
  const auto b = MakeBox({0, 0, 0.5}, {1, 1, 1}, M_PI / 2);
  EXPECT_NEAR(BoxIoU(a, b), 1.0, 1e-12);
}

TEST(Box3, EighthTurnGivesTheRegularOctagon) {
  const auto a = MakeBox({0, 0, 0.5}, {1, 1, 1}, 0);
  const auto b = MakeBox({0, 0, 0.5}, {1, 1, 1}, M_PI / 4);
  EXPECT_NEAR(FootprintIntersectionArea(a, b), 2 * (std::sqrt(2.0) - 1), 1e-12);
}

TEST(Box3, RotatedAndShiftedAgreesWithAGridEstimate) {
  const auto a = MakeBox({0.1, -0.2, 0.5}, {1.4, 0.7, 1.0}, 0.4);
  const auto b = MakeBox({0.5, 0.1, 0.3}, {0.9, 1.1, 0.6}, -0.9);
  const double grid = GridIntersectionVolume(a, b);
  // The grid's cell is 2 cm: its estimate is good to about a percent here.
  EXPECT_NEAR(IntersectionVolume(a, b), grid, 0.01 * grid + 1e-3);
  EXPECT_GT(grid, 0.1);
}

TEST(Box3, DisjointInZOrXYHasNoIntersection) {
  const auto a = MakeBox({0, 0, 0.5}, {1, 1, 1}, 0);
  EXPECT_EQ(IntersectionVolume(a, MakeBox({0, 0, 2.0}, {1, 1, 1}, 0)), 0.0);
  EXPECT_EQ(IntersectionVolume(a, MakeBox({3, 0, 0.5}, {1, 1, 1}, 0.2)), 0.0);
  EXPECT_EQ(BoxIoU(a, MakeBox({0, 0, 0.5}, {0, 0, 0}, 0)), 0.0);
}

TEST(Box3, YawErrorIsModuloAHalfTurn) {
  EXPECT_NEAR(BoxYawError(0.1, 0.1 + M_PI), 0.0, 1e-12);
  EXPECT_NEAR(BoxYawError(0.0, 3.0), M_PI - 3.0, 1e-12);
  EXPECT_NEAR(BoxYawError(-0.2, 0.3), 0.5, 1e-12);
  EXPECT_LE(BoxYawError(0.0, M_PI / 2), M_PI / 2 + 1e-12);
}

TEST(Box3, OrientationErrorComparesTheLongAxes) {
  // The same box written two ways: (2, 1) at yaw 0 and (1, 2) at a quarter turn.
  const auto a = MakeBox({0, 0, 0}, {2, 1, 1}, 0.0);
  const auto b = MakeBox({0, 0, 0}, {1, 2, 1}, M_PI / 2);
  EXPECT_NEAR(BoxIoU(a, b), 1.0, 1e-12);
  EXPECT_NEAR(BoxYawError(a.yaw, b.yaw), M_PI / 2, 1e-12);  // the yaws alone disagree
  EXPECT_NEAR(BoxOrientationError(a, b), 0.0, 1e-12);
  EXPECT_NEAR(BoxOrientationError(a, MakeBox({0, 0, 0}, {1, 2, 1}, M_PI / 2 + 0.2)), 0.2, 1e-12);
  EXPECT_NEAR(LongAxisYaw(MakeBox({0, 0, 0}, {1, 3, 1}, 0.1)), 0.1 + M_PI / 2, 1e-12);
}

TEST(Box3, ValidityRejectsNegativeAndNonFinite) {
  EXPECT_TRUE(MakeBox({0, 0, 0}, {1, 1, 1}, 0).IsValid());
  EXPECT_FALSE(MakeBox({0, 0, 0}, {-1, 1, 1}, 0).IsValid());
  EXPECT_FALSE(MakeBox({0, NAN, 0}, {1, 1, 1}, 0).IsValid());
}

TEST(Box3, CornersSpanTheBox) {
  const auto a = MakeBox({1, 2, 3}, {2, 1, 4}, M_PI / 2);
  const auto c = a.Corners();
  Eigen::Vector3d lo = c[0], hi = c[0];
  for (const auto& p : c) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  // A quarter turn swaps the x and y extents.
  EXPECT_NEAR((hi - lo).x(), 1.0, 1e-12);
  EXPECT_NEAR((hi - lo).y(), 2.0, 1e-12);
  EXPECT_NEAR((hi - lo).z(), 4.0, 1e-12);
}

}  // namespace
}  // namespace semslam
