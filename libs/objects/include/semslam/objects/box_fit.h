// Gravity-aligned boxes of point clouds (issue 19 item 4): up = world +z. The footprint is the
// minimum-area rectangle of the points' xy convex hull (rotating calipers: one candidate per hull
// edge), the height the z extent between two percentiles. The box's x axis is the rectangle's
// longer side; yaw is in (-pi/2, pi/2].
#pragma once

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

// An empty cloud gives a zero box.
OrientedBox3 FitGravityAlignedBox(const std::vector<Eigen::Vector3f>& points, const BoxFitOptions& options = {});

// The box of a footprint hull (counter-clockwise, e.g. ConvexHull2d's) and a z extent [z0, z1]:
// FitGravityAlignedBox's footprint step. An empty hull gives a zero footprint.
OrientedBox3 BoxFromFootprintHull(const std::vector<Eigen::Vector2d>& hull, double z0, double z1);

// Convex hull of 2D points, counter-clockwise, no collinear points (Andrew's monotone chain).
std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> points);

// Wraps an angle to (-pi/2, pi/2] (box yaws are defined modulo a half turn).
double WrapHalfTurn(double angle);

}  // namespace semslam::objects
