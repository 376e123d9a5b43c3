// Geometric structure labeller: floor, walls and ceiling from a depth image and the gravity
// direction (from the IMU, a dataset's gravity file, or estimated from the dominant horizontal
// surfaces). Normals come from PCA over windows of a pixel grid; the floor / ceiling are the
// lowest / highest horizontal planes with (almost) nothing below / above them, walls are vertical
// RANSAC planes with (almost) nothing behind them. Output ids are semslam::indoor ids
// (kFloor, kWall, kCeiling, kUnknown for everything else).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/status.h"

namespace semslam::segmentation {

struct StructureOptions {
  // Normals and plane fitting on every n-th pixel (labels at full resolution). 0 = auto:
  // round(max(width, height) / 160), so the normal window covers the same field of view at any
  // resolution (2 at 320x240, 4 at 640x480); a window of a few pixels at 640x480 sees depth
  // quantization and noise steps instead of the surface.
  int grid_step_px = 0;
  int normal_window_cells = 4;           // normals: PCA over (2n+1)^2 grid cells around the point
  double max_depth_jump = 0.05;          // no normal when the window's mean depth is off by more than this fraction
  double max_curvature = 0.08;           // no normal when lambda_min / sum(lambda) exceeds this (edges, corners)
  double horizontal_tolerance_deg = 20;  // |angle(normal, up)| for floor / ceiling candidates
  double vertical_tolerance_deg = 20;    // |90 deg - angle(normal, up)| for wall candidates
  double plane_distance_m = 0.03;        // inlier distance at 1 m; grows linearly with depth (Kinect noise)
  // Labels: a pixel within this fraction of the inlier distance of a plane takes the plane's class
  // even when its window normal disagrees (windows straddling a depth edge or a corner); farther
  // out, up to the inlier distance, its normal must agree with the plane's.
  double on_plane_fraction = 0.33;
  double min_plane_fraction = 0.02;  // a wall / ceiling needs this fraction of the valid grid points
  // The floor is the lowest horizontal plane with (almost) nothing below it; that evidence lets a
  // small visible floor patch (the bottom rows of a forward-looking frame) count from this fraction.
  double min_floor_fraction = 0.003;
  double max_beyond_fraction = 0.03;  // at most this fraction of points below a floor / behind a wall
  // ... by more than this margin (plus the inlier distance). Recesses shallower than this (window
  // and door reveals, niches: typically 10-25 cm) do not count against the wall they are set in.
  double beyond_margin_m = 0.10;
  // A vertical plane parallel to a larger wall and behind it by more than plane_distance_m and less
  // than this is a recess (a door or window in its reveal, a niche): not labelled wall.
  double max_recess_m = 0.30;
  int max_walls = 6;
  int ransac_iterations = 300;
  uint32_t seed = 7;
  double max_depth_m = 10.0;  // depth beyond this is ignored

  Status Check() const;
};

struct StructurePlane {
  uint16_t label = 0;      // indoor::kFloor / kWall / kCeiling
  Eigen::Vector3d normal;  // unit, camera frame, pointing towards the camera side
  double offset = 0;       // normal . p + offset = 0 on the plane
  size_t support = 0;      // grid inliers
};

struct StructureResult {
  LabelImage labels;                 // depth image resolution, indoor ids
  Eigen::Vector3d up_cam{0, -1, 0};  // unit "up" (against gravity) in the camera frame used
  bool up_estimated = false;         // true when estimated from the depth image
  std::vector<StructurePlane> planes;
};

// gravity_cam: direction of gravity (pointing down) in the camera frame; nullopt = estimate
// "up" from the dominant horizontal surfaces, starting from the camera's -y axis.
Expected<StructureResult> LabelStructure(const DepthImage& depth, const Camera& camera,
                                         const std::optional<Eigen::Vector3d>& gravity_cam,
                                         const StructureOptions& options = {});

}  // namespace semslam::segmentation
