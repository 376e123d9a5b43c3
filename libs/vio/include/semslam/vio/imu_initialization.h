// Depth-aided visual-inertial initialization (a pure function): the gyroscope bias from the
// keyframes' relative rotations, then the keyframe velocities and gravity by linear least squares
// with the metric translations that RGB-D odometry gives (no scale unknown, unlike monocular
// VINS-Mono), then gravity refined on its tangent space (2 DoF, fixed magnitude). The accelerometer
// bias is left at zero (it is nearly inseparable from gravity's direction over a short window;
// the window estimates it). Checks: rotation and acceleration excitation, the unconstrained
// gravity's magnitude, the residual; a result that fails one says which.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/rigid3.h"
#include "semslam/vio/imu_preintegration.h"

namespace semslam::vio {

struct ImuInitializationOptions {
  double gravity_m_s2 = 9.81;
  // Excitation checks: the largest rotation between any keyframe and the first, and the standard
  // deviation over the keyframe intervals of the mean world acceleration (gravity removed).
  double min_rotation_deg = 10.0;
  double min_accel_std_m_s2 = 0.1;
  // The unconstrained least-squares gravity's norm must be within this fraction of gravity_m_s2.
  double max_gravity_norm_error = 0.1;
  // Gyroscope bias: a MAP estimate. Each interval's rotation residual is weighted by its
  // preintegrated rotation covariance plus the visual relative rotation's noise
  // (rotation_sigma_deg per keyframe pair); the prior is zero-mean with gyro_bias_prior_sigma_rad_s
  // per axis (about 1 deg/s: a consumer MEMS gyroscope's turn-on bias). Over a short window the
  // rotations cannot separate a small bias from their own noise (0.1 deg over 0.2 s is 0.009 rad/s);
  // the prior keeps such a window's estimate near zero instead of fitting the noise.
  double rotation_sigma_deg = 0.1;
  double gyro_bias_prior_sigma_rad_s = 0.02;
  int gyro_bias_iterations = 3;     // Gauss-Newton steps, each followed by re-integration
  int gravity_refine_iterations = 4;
  bool IsValid(std::string* error) const;
};

struct ImuInitializationResult {
  bool success = false;
  std::string reason;  // why it failed (empty on success)
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d gravity_world = Eigen::Vector3d::Zero();  // in the keyframes' world frame, |g| fixed
  std::vector<Eigen::Vector3d> velocities_world;             // of the IMU, one per keyframe
  // The measured excitation and the unconstrained gravity norm (for run.json and diagnostics).
  double rotation_deg = 0;
  double accel_std_m_s2 = 0;
  double unconstrained_gravity_m_s2 = 0;
};

// keyframe world_from_cam poses (metric, any world frame) and the preintegrations between
// consecutive keyframes (size = poses - 1, at any linearization bias; re-integrated here with the
// estimated gyroscope bias, accelerometer bias zero). imu_from_cam: the camera-IMU extrinsic.
ImuInitializationResult InitializeVisualInertial(const std::vector<Rigid3d>& world_from_cam,
                                                 std::vector<ImuPreintegration>* preintegrations,
                                                 const Rigid3d& imu_from_cam,
                                                 const ImuInitializationOptions& options = {});

}  // namespace semslam::vio
