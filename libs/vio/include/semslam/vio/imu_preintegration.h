// IMU preintegration on the manifold (Forster, Carlone, Dellaert, Scaramuzza, "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017) with VINS-Mono's midpoint
// rule between consecutive samples, and the IMU factor's residual with analytic Jacobians (the
// Ceres cost function in src/window_factors.h wraps it, as for the visual factors in factors.h).
//
// Conventions. The IMU measures, in its own frame I,
//   gyro  = omega + b_g + n_g,       accel = R^T (a_world - g_world) + b_a + n_a,
// with world_from_imu = (R, p), velocity v in the world, g_world the gravity vector (e.g.
// (0, 0, -9.81)). Between keyframes i and j the deltas (bias-corrected, gravity-free) satisfy
//   R_j = R_i dR,   v_j = v_i + g dt + R_i dv,   p_j = p_i + v_i dt + 1/2 g dt^2 + R_i dp.
// Error states, covariance, Jacobians and residuals use one order (15 entries):
//   [rotation (3), velocity (3), position (3), gyro bias (3), accel bias (3)]
// with rotation errors on the right: dR_true = dR Exp(delta_theta).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "semslam/core/imu.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::vio {

using Vector15d = Eigen::Matrix<double, 15, 1>;
using Matrix15d = Eigen::Matrix<double, 15, 15>;

// Offsets of the blocks of the 15-entry error state.
enum ImuErrorBlock : int { kImuRot = 0, kImuVel = 3, kImuPos = 6, kImuBg = 9, kImuBa = 12 };

struct ImuBias {
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // m/s^2
};

struct ImuPreintegrationOptions {
  // Continuous-time densities (Kalibr / EuRoC sensor.yaml; calibration.yaml's imu_noise), all > 0.
  ImuNoise noise;
  // UpdateBias re-integrates when the bias moves this far from the linearization bias (infinity
  // norm per sensor); inside, the first-order correction is used (VINS-Mono's thresholds).
  double reintegrate_gyro_bias_rad_s = 0.01;
  double reintegrate_accel_bias_m_s2 = 0.1;

  // Ceres-style: false and a message naming the field when a value is out of range.
  bool IsValid(std::string* error) const;
};

// Gravity-free relative motion between two stamps in the frame of the first IMU pose.
struct ImuDeltas {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

class ImuPreintegration {
 public:
  // Options must be valid (SEMSLAM_CHECK): validate them with IsValid where they come from input.
  ImuPreintegration(const ImuPreintegrationOptions& options, const ImuBias& linearization_bias);

  // One midpoint step of dt_s > 0 seconds between two consecutive measurements.
  void Integrate(double dt_s, const Eigen::Vector3d& gyro0, const Eigen::Vector3d& accel0,
                 const Eigen::Vector3d& gyro1, const Eigen::Vector3d& accel1);

  // Re-runs every step with another linearization bias (deltas, Jacobians and covariance).
  void Reintegrate(const ImuBias& bias);
  // True when `bias` is beyond the options' thresholds from linearization_bias().
  bool NeedsReintegration(const ImuBias& bias) const;
  // Re-integrates when NeedsReintegration(bias); returns whether it did.
  bool UpdateBias(const ImuBias& bias);

  // Deltas at the linearization bias, and corrected to first order for another bias
  // (Forster eq. 44: dR Exp(J_R^bg db_g), dv + J_v^bg db_g + J_v^ba db_a, likewise dp).
  const ImuDeltas& deltas() const { return deltas_; }
  ImuDeltas Corrected(const ImuBias& bias) const;

  double duration_s() const { return duration_s_; }
  size_t num_steps() const { return steps_.size(); }
  const ImuBias& linearization_bias() const { return bias_; }
  const ImuPreintegrationOptions& options() const { return options_; }
  // Covariance of the 15-entry error state at the end (bias rows: the random walk over duration).
  const Matrix15d& covariance() const { return covariance_; }
  // d(error state at the end) / d(error state at the start); its columns kImuBg / kImuBa are the
  // first-order bias Jacobians of the deltas.
  const Matrix15d& jacobian() const { return jacobian_; }
  // Upper-triangular S with S^T S = covariance()^-1 (whitens a 15-entry residual).
  Matrix15d SqrtInformation() const;

 private:
  struct Step {
    double dt;
    Eigen::Vector3d gyro0, accel0, gyro1, accel1;
  };
  void Propagate(const Step& step);

  ImuPreintegrationOptions options_;
  ImuBias bias_;
  ImuDeltas deltas_;
  double duration_s_ = 0;
  Matrix15d covariance_ = Matrix15d::Zero();
  Matrix15d jacobian_ = Matrix15d::Identity();
  std::vector<Step> steps_;  // kept for Reintegrate
};

// The measurement at t_ns interpolated linearly between the samples around it; samples sorted by
// stamp, t_ns inside [front, back] (SEMSLAM_CHECK).
ImuSample InterpolateImu(const ImuSamples& samples, int64_t t_ns);

// Preintegration over [t0_ns, t1_ns] of a sorted sample stream: the measurements at t0 and t1 are
// interpolated, the samples strictly between are used as they are. kFailedPrecondition when the
// samples do not cover the interval or t1 <= t0; kInvalidArgument for invalid options.
Expected<ImuPreintegration> PreintegrateBetween(const ImuSamples& samples, int64_t t0_ns, int64_t t1_ns,
                                                const ImuPreintegrationOptions& options, const ImuBias& bias);

// A keyframe's inertial state: the IMU pose, its world velocity and the biases.
struct ImuState {
  Rigid3d world_from_imu;
  Eigen::Vector3d velocity_world = Eigen::Vector3d::Zero();
  ImuBias bias;
};

// State j predicted from state i (its bias, first-order corrected deltas); the bias is kept.
ImuState PredictImuState(const ImuPreintegration& pre, const ImuState& i, const Eigen::Vector3d& gravity_world);

// Jacobians of ImuResidual on the estimator's manifold: pose tangent [dt; dphi] with
// t <- t + dt, R <- R Exp(dphi) (factors.h's BoxPlus), speed-bias tangent [dv; db_g; db_a].
struct ImuResidualJacobians {
  Eigen::Matrix<double, 15, 6> pose_i, pose_j;
  Eigen::Matrix<double, 15, 9> speed_bias_i, speed_bias_j;
};

// The IMU factor's residual between two keyframe states (not whitened; multiply by
// SqrtInformation()), with the deltas corrected to the bias of i:
//   r_R = Log(dR~^T R_i^T R_j)
//   r_v = R_i^T (v_j - v_i - g dt) - dv~
//   r_p = R_i^T (p_j - p_i - v_i dt - 1/2 g dt^2) - dp~
//   r_bg = b_g,j - b_g,i,   r_ba = b_a,j - b_a,i        (the bias random-walk residual)
Vector15d ImuResidual(const ImuPreintegration& pre, const ImuState& i, const ImuState& j,
                      const Eigen::Vector3d& gravity_world, ImuResidualJacobians* jacobians = nullptr);

}  // namespace semslam::vio
