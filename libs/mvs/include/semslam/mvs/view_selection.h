// Dynamic-baseline view selection (004 Sec. 3.2). Depth error grows as depth^2 / (f * baseline)
// for a given matching error, while matching degrades as the triangulation angle and the
// perspective change grow; a source view is therefore scored by how far its baseline / depth
// ratio rho and its triangulation angle theta are from their targets:
//   cost = ((rho - rho*) / rho*)^2 + ((theta - theta*) / theta*)^2 + (1 - overlap)
// Views outside [min_baseline_ratio, max_baseline_ratio], [min_angle_deg, max_angle_deg] or with
// an overlap below min_overlap are rejected; the max_views cheapest of the rest are taken, so the
// number of views follows the motion, not a fixed count or spacing. The scene depth and the points
// the angle is measured at come from sparse points seen by the reference when given, else from a
// depth (the middle of the search domain) along a 5x5 grid of the reference's rays.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/camera.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::mvs {

struct ViewSelectionOptions {
  double target_baseline_ratio = 0.2;  // rho*: baseline / scene depth
  double min_baseline_ratio = 0.04;
  double max_baseline_ratio = 0.6;
  double target_angle_deg = 12.0;      // theta*: median triangulation angle at the scene points
  double min_angle_deg = 2.0;
  double max_angle_deg = 40.0;
  double min_overlap = 0.5;            // fraction of the reference's scene points seen by the source
  int max_views = 6;
  Status Check() const;
};

struct ViewCandidate {
  size_t index = 0;          // into the pose list
  double baseline_m = 0;
  double baseline_ratio = 0;
  double angle_deg = 0;
  double overlap = 0;
  double cost = 0;
};

// Scene points of the reference for view selection: the sparse points in front of the reference
// and inside its image when there are at least 5 of them, else the 5x5 grid of rays at depth_m.
std::vector<Eigen::Vector3d> ReferenceScenePoints(const Camera& camera, const Rigid3d& world_from_ref,
                                                  const std::vector<Eigen::Vector3d>& sparse_points, double depth_m);

// Scores `candidate` as a source for `reference` at the scene points (world frame).
ViewCandidate ScoreSourceView(const Camera& camera, const Rigid3d& world_from_ref, const Rigid3d& world_from_src,
                              const std::vector<Eigen::Vector3d>& scene_points);

// Accepted source views for poses[reference], cheapest first (at most max_views).
std::vector<ViewCandidate> SelectSourceViews(size_t reference, const std::vector<Rigid3d>& world_from_cam,
                                             const Camera& camera, const std::vector<Eigen::Vector3d>& scene_points,
                                             const ViewSelectionOptions& options);

// Keyframes along a sequence: the first pose, then each pose whose baseline / depth ratio to the
// last keyframe reaches keyframe_baseline_ratio (or whose viewing direction turned by more than
// max_rotation_deg), depth_m being the scene depth.
std::vector<size_t> SelectKeyframes(const std::vector<Rigid3d>& world_from_cam, double depth_m,
                                    double keyframe_baseline_ratio, double max_rotation_deg);

}  // namespace semslam::mvs
