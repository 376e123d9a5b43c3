#include "semslam/vio/imu_initialization.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "semslam/core/check.h"
#include "semslam/core/so3.h"

namespace semslam::vio {

namespace {

constexpr double kInitPi = 3.14159265358979323846;

bool InitCheckPositive(double v, const char* name, std::string* error) {
  if (std::isfinite(v) && v > 0) return true;
  if (error != nullptr) *error = std::string(name) + " must be a finite number > 0, found " + std::to_string(v);
  return false;
}

// Gauss-Newton on sum_k |Log(dR_k(b_g)^T R_k^T R_k+1)|^2_W_k + |b_g|^2 / sigma_b^2 with
// dR_k(b + d) ~ dR_k(b) Exp(J_k d), W_k = (Sigma_rot,k + sigma_v^2 I)^-1: each step solves
// (sum J^T W J + I / sigma_b^2) d = sum J^T W r - b / sigma_b^2 and re-integrates every interval.
Eigen::Vector3d InitSolveGyroBias(const std::vector<Rigid3d>& world_from_imu, std::vector<ImuPreintegration>* pre,
                                  const ImuInitializationOptions& o) {
  const double sigma_v = o.rotation_sigma_deg * kInitPi / 180.0;
  const double prior_info = 1.0 / (o.gyro_bias_prior_sigma_rad_s * o.gyro_bias_prior_sigma_rad_s);
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  for (auto& p : *pre) p.Reintegrate(ImuBias{bg, Eigen::Vector3d::Zero()});
  for (int it = 0; it < o.gyro_bias_iterations; ++it) {
    Eigen::Matrix3d A = prior_info * Eigen::Matrix3d::Identity();
    Eigen::Vector3d b = -prior_info * bg;
    for (size_t k = 0; k < pre->size(); ++k) {
      const Eigen::Quaterniond rel = world_from_imu[k].rotation.conjugate() * world_from_imu[k + 1].rotation;
      const ImuPreintegration& p = (*pre)[k];
      const Eigen::Vector3d r = LogSO3(p.deltas().rotation.conjugate() * rel);
      const Eigen::Matrix3d J = p.jacobian().block<3, 3>(kImuRot, kImuBg);
      const Eigen::Matrix3d cov =
          p.covariance().block<3, 3>(kImuRot, kImuRot) + sigma_v * sigma_v * Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d W = cov.inverse();
      A += J.transpose() * W * J;
      b += J.transpose() * W * r;
    }
    bg += A.ldlt().solve(b);
    for (auto& p : *pre) p.Reintegrate(ImuBias{bg, Eigen::Vector3d::Zero()});
  }
  return bg;
}

// Linear least squares for the keyframe velocities and g = g0 + B w (B: 3 x m, m = 3 for the
// unconstrained gravity with g0 = 0, m = 2 for the tangent-space refinement). Per interval k:
//   v_k dt + 1/2 dt^2 g = p_k+1 - p_k - R_k dp_k,     v_k+1 - v_k - dt g = R_k dv_k.
Eigen::VectorXd InitSolveVelocitiesGravity(const std::vector<Rigid3d>& world_from_imu,
                                           const std::vector<ImuPreintegration>& pre, const Eigen::Vector3d& g0,
                                           const Eigen::MatrixXd& B) {
  const int n = static_cast<int>(world_from_imu.size());
  const int m = static_cast<int>(B.cols());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6 * (n - 1), 3 * n + m);
  Eigen::VectorXd y(6 * (n - 1));
  for (int k = 0; k + 1 < n; ++k) {
    const ImuPreintegration& p = pre[static_cast<size_t>(k)];
    const double dt = p.duration_s();
    const Eigen::Matrix3d Rk = world_from_imu[static_cast<size_t>(k)].rotation.toRotationMatrix();
    const Eigen::Vector3d& pk = world_from_imu[static_cast<size_t>(k)].translation;
    const Eigen::Vector3d& pk1 = world_from_imu[static_cast<size_t>(k) + 1].translation;
    const int row = 6 * k;
    A.block<3, 3>(row, 3 * k) = Eigen::Matrix3d::Identity() * dt;
    A.block(row, 3 * n, 3, m) = 0.5 * dt * dt * B;
    y.segment<3>(row) = pk1 - pk - Rk * p.deltas().position - 0.5 * dt * dt * g0;
    A.block<3, 3>(row + 3, 3 * k) = -Eigen::Matrix3d::Identity();
    A.block<3, 3>(row + 3, 3 * k + 3) = Eigen::Matrix3d::Identity();
    A.block(row + 3, 3 * n, 3, m) = -dt * B;
    y.segment<3>(row + 3) = Rk * p.deltas().velocity + dt * g0;
  }
  return A.colPivHouseholderQr().solve(y);
}

// Two unit vectors orthogonal to g (the tangent basis of the sphere |g| = const at g).
Eigen::Matrix<double, 3, 2> InitTangentBasis(const Eigen::Vector3d& g) {
  const Eigen::Vector3d a = g.normalized();
  const Eigen::Vector3d tmp = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = (tmp - a * a.dot(tmp)).normalized();
  B.col(1) = a.cross(B.col(0));
  return B;
}

// Excitation: the largest rotation from the first keyframe, and the spread of the intervals'
// mean gravity-free world accelerations R_k dv_k / dt_k.
void InitMeasureExcitation(const std::vector<Rigid3d>& world_from_imu, const std::vector<ImuPreintegration>& pre,
                           ImuInitializationResult* out) {
  double max_angle = 0;
  for (const Rigid3d& T : world_from_imu)
    max_angle = std::max(max_angle, RotationAngle(world_from_imu.front().rotation.conjugate() * T.rotation));
  out->rotation_deg = max_angle * 180.0 / kInitPi;
  std::vector<Eigen::Vector3d> acc;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < pre.size(); ++k) {
    acc.push_back(world_from_imu[k].rotation * pre[k].deltas().velocity / pre[k].duration_s());
    mean += acc.back();
  }
  mean /= static_cast<double>(acc.size());
  double var = 0;
  for (const auto& a : acc) var += (a - mean).squaredNorm();
  out->accel_std_m_s2 = std::sqrt(var / static_cast<double>(acc.size()));
}

std::string InitNum(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

}  // namespace

bool ImuInitializationOptions::IsValid(std::string* error) const {
  if (!InitCheckPositive(gravity_m_s2, "gravity_m_s2", error) ||
      !InitCheckPositive(max_gravity_norm_error, "max_gravity_norm_error", error))
    return false;
  if (!(min_rotation_deg >= 0) || !(min_accel_std_m_s2 >= 0)) {
    if (error != nullptr) *error = "min_rotation_deg and min_accel_std_m_s2 must be >= 0";
    return false;
  }
  if (!InitCheckPositive(rotation_sigma_deg, "rotation_sigma_deg", error) ||
      !InitCheckPositive(gyro_bias_prior_sigma_rad_s, "gyro_bias_prior_sigma_rad_s", error))
    return false;
  if (gyro_bias_iterations < 1 || gravity_refine_iterations < 1) {
    if (error != nullptr) *error = "gyro_bias_iterations and gravity_refine_iterations must be >= 1";
    return false;
  }
  return true;
}

ImuInitializationResult InitializeVisualInertial(const std::vector<Rigid3d>& world_from_cam,
                                                 std::vector<ImuPreintegration>* pre, const Rigid3d& imu_from_cam,
                                                 const ImuInitializationOptions& o) {
  std::string error;
  SEMSLAM_CHECK_MSG(o.IsValid(&error), error);
  SEMSLAM_CHECK(pre != nullptr);
  SEMSLAM_CHECK_EQ(pre->size() + 1, world_from_cam.size());
  ImuInitializationResult out;
  if (world_from_cam.size() < 3) {
    out.reason = "needs at least 3 keyframes, has " + std::to_string(world_from_cam.size());
    return out;
  }
  const Rigid3d cam_from_imu = imu_from_cam.Inverse();
  std::vector<Rigid3d> world_from_imu;
  for (const Rigid3d& T : world_from_cam) world_from_imu.push_back(T * cam_from_imu);

  InitMeasureExcitation(world_from_imu, *pre, &out);
  if (out.rotation_deg < o.min_rotation_deg) {
    out.reason = "not enough rotation: " + InitNum(out.rotation_deg) + " deg, needs " + InitNum(o.min_rotation_deg);
    return out;
  }
  out.gyro_bias = InitSolveGyroBias(world_from_imu, pre, o);
  InitMeasureExcitation(world_from_imu, *pre, &out);  // with the bias-corrected deltas
  if (out.accel_std_m_s2 < o.min_accel_std_m_s2) {
    out.reason = "not enough acceleration: " + InitNum(out.accel_std_m_s2) + " m/s^2 (std), needs " +
                 InitNum(o.min_accel_std_m_s2);
    return out;
  }

  const int n = static_cast<int>(world_from_imu.size());
  const Eigen::VectorXd x0 =
      InitSolveVelocitiesGravity(world_from_imu, *pre, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  const Eigen::Vector3d g_free = x0.tail<3>();
  out.unconstrained_gravity_m_s2 = g_free.norm();
  if (!(std::abs(out.unconstrained_gravity_m_s2 - o.gravity_m_s2) <= o.max_gravity_norm_error * o.gravity_m_s2)) {
    out.reason = "gravity norm " + InitNum(out.unconstrained_gravity_m_s2) + " m/s^2 is not within " +
                 InitNum(100 * o.max_gravity_norm_error) + " % of " + InitNum(o.gravity_m_s2);
    return out;
  }
  Eigen::Vector3d g = g_free.normalized() * o.gravity_m_s2;
  Eigen::VectorXd x = x0;
  for (int it = 0; it < o.gravity_refine_iterations; ++it) {
    const Eigen::Matrix<double, 3, 2> B = InitTangentBasis(g);
    x = InitSolveVelocitiesGravity(world_from_imu, *pre, g, B);
    g = (g + B * x.tail<2>()).normalized() * o.gravity_m_s2;
  }
  out.gravity_world = g;
  for (int k = 0; k < n; ++k) out.velocities_world.push_back(x.segment<3>(3 * k));
  out.success = true;
  return out;
}

}  // namespace semslam::vio
