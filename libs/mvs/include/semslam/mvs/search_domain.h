// Dynamic search domain (004 Sec. 3.3): a plane fitted by RANSAC to the scene's points (sparse
// points, or the previous keyframe's depth back-projected) bounds each pixel's depth interval: the
// ray of the pixel is cut by the two planes parallel to the fitted one at the low and high
// quantiles of the points' signed distances (widened by a margin), and the interval is
// intersected with the global [min_depth, max_depth]. A pixel whose ray is nearly parallel to the
// plane keeps the global interval.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"
#include "semslam/mvs/mvs_image.h"

namespace semslam::mvs {

struct PlaneRansacOptions {
  double inlier_threshold_m = 1.0;  // point-to-plane distance of an inlier
  int iterations = 200;
  double quantile = 0.01;           // the residual band is [q, 1 - q] of all points' signed distances
  uint64_t seed = 1;
};

struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit; plane normal . x = offset (world)
  double offset = 0;
  double residual_low = 0;   // signed-distance quantiles of the points
  double residual_high = 0;
  size_t inliers = 0;
  size_t points = 0;
};

// Fails (kFailedPrecondition) with fewer than 3 points or when every sample is degenerate.
Expected<PlaneFit> FitPlaneRansac(const std::vector<Eigen::Vector3d>& points, const PlaneRansacOptions& options);

struct SearchDomainOptions {
  double margin_ratio = 0.25;  // the band widened by this fraction of its width on each side
  double min_band_m = 0.5;     // the band is at least this wide
};

DepthDomain DomainFromPlane(const Camera& camera, const Rigid3d& world_from_cam, const PlaneFit& plane,
                            double min_depth_m, double max_depth_m, const SearchDomainOptions& options);

// World points of a depth map (every stride-th pixel in x and y, depth > 0).
std::vector<Eigen::Vector3d> PointsFromDepth(const DepthImage& depth, const Camera& camera,
                                             const Rigid3d& world_from_cam, int stride);

}  // namespace semslam::mvs
