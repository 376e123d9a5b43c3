// Gravity-aligned boxes of point clouds (issue 19 item 4): up = world +z. The footprint is a
// rectangle around the points' xy convex hull, the height the z extent between two percentiles.
// Its direction: the dominant horizontal direction of the object's vertical faces when YawVotes
// (their surface normals, modulo a quarter turn) show one; else the minimum-area rectangle of the
// hull (rotating calipers: one candidate per hull edge). The minimum-area rectangle alone turns
// partial views: a footprint seen as a right triangle (two faces cut by an occluding edge) has the
// same area along a leg as along the hypotenuse, and the hull's occlusion edges are not faces;
// the normals of the faces that were seen are. The box's x axis is the rectangle's longer side;
// yaw is in (-pi/2, pi/2].
#pragma once

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/box3.h"

namespace semslam::objects {

struct BoxFitOptions {
  // z extent between these quantiles of the points' z (0 and 1: min and max). The footprint always
  // uses every point (outliers are removed before, by the observation filter).
  double z_low_quantile = 0.0;
  double z_high_quantile = 1.0;
  bool IsValid() const { return z_low_quantile >= 0 && z_low_quantile < z_high_quantile && z_high_quantile <= 1; }
};

// Votes of the horizontal directions of surface normals modulo a quarter turn, in 1-degree bins:
// a rectilinear object's vertical faces all vote for its yaw (mod 90 deg), a round one spreads.
struct YawVotes {
  std::array<double, 90> bins{};
  double total = 0;
  void Add(double angle_rad, double weight = 1.0);
  void Merge(const YawVotes& other);
  // The dominant direction (rad, in [0, pi/2)): the +-3 bins around the fullest bin, when they hold
  // at least half of at least 20 votes, as their weighted mean; nullopt otherwise (no rectilinear
  // faces, or too few).
  std::optional<double> Dominant() const;
};

// An empty cloud gives a zero box. votes (optional): the footprint's direction (see above).
OrientedBox3 FitGravityAlignedBox(const std::vector<Eigen::Vector3f>& points, const BoxFitOptions& options = {},
                                  const YawVotes* votes = nullptr);

// The box of a footprint hull (counter-clockwise, e.g. ConvexHull2d's) and a z extent [z0, z1]:
// FitGravityAlignedBox's footprint step. An empty hull gives a zero footprint.
OrientedBox3 BoxFromFootprintHull(const std::vector<Eigen::Vector2d>& hull, double z0, double z1,
                                  const YawVotes* votes = nullptr);

// Convex hull of 2D points, counter-clockwise, no collinear points (Andrew's monotone chain).
std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> points);
// The same hull, sorting *points in place (they are left sorted and deduplicated) with *chain as
// the monotone chain's buffer: a caller that keeps both between calls allocates only the result.
std::vector<Eigen::Vector2d> ConvexHull2dInPlace(std::vector<Eigen::Vector2d>* points,
                                                 std::vector<Eigen::Vector2d>* chain);

// Wraps an angle to (-pi/2, pi/2] (box yaws are defined modulo a half turn).
double WrapHalfTurn(double angle);

}  // namespace semslam::objects
