// Least-squares alignment of two paired point sets: the one implementation every stage uses
// (trajectory evaluation's SE(3)/Sim(3) alignment, the odometry's 3-point RANSAC hypotheses).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam {

// Umeyama 1991 (through Eigen::umeyama): y_from_x minimising sum |y_i - (s R x_i + t)|^2, with
// s = 1 unless with_scale. Fails (kFailedPrecondition, the message says why) on fewer than 3
// pairs; with_scale also when the x points coincide (scale undetermined); and when
// require_rotation and the paired points are collinear (rotation about the line undetermined).
// Scale-only and TUM-compatible SE(3) alignment pass require_rotation = false.
Expected<Sim3d> UmeyamaAlignment(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y,
                                 bool with_scale, bool require_rotation = true);

}  // namespace semslam
