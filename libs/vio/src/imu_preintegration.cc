#include "semslam/vio/imu_preintegration.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "semslam/core/check.h"
#include "semslam/core/so3.h"

namespace semslam::vio {

namespace {

// Noise of one midpoint step: gyro and accel white noise (discrete variance sigma^2 / dt) and
// the bias random walks (sigma^2 dt).
using ImuNoiseJacobian = Eigen::Matrix<double, 15, 12>;

bool ImuCheckPositive(double v, const char* name, std::string* error) {
  if (std::isfinite(v) && v > 0) return true;
  if (error != nullptr) *error = std::string(name) + " must be a finite number > 0, found " + std::to_string(v);
  return false;
}

}  // namespace

bool ImuPreintegrationOptions::IsValid(std::string* error) const {
  return ImuCheckPositive(noise.gyro_noise_density, "gyro_noise_density", error) &&
         ImuCheckPositive(noise.gyro_random_walk, "gyro_random_walk", error) &&
         ImuCheckPositive(noise.accel_noise_density, "accel_noise_density", error) &&
         ImuCheckPositive(noise.accel_random_walk, "accel_random_walk", error) &&
         ImuCheckPositive(reintegrate_gyro_bias_rad_s, "reintegrate_gyro_bias_rad_s", error) &&
         ImuCheckPositive(reintegrate_accel_bias_m_s2, "reintegrate_accel_bias_m_s2", error);
}

ImuPreintegration::ImuPreintegration(const ImuPreintegrationOptions& options, const ImuBias& linearization_bias)
    : options_(options), bias_(linearization_bias) {
  std::string error;
  SEMSLAM_CHECK_MSG(options.IsValid(&error), error);
}

void ImuPreintegration::Integrate(double dt_s, const Eigen::Vector3d& gyro0, const Eigen::Vector3d& accel0,
                                  const Eigen::Vector3d& gyro1, const Eigen::Vector3d& accel1) {
  SEMSLAM_CHECK_MSG(dt_s > 0 && std::isfinite(dt_s), "IMU step must be > 0 s");
  steps_.push_back({dt_s, gyro0, accel0, gyro1, accel1});
  Propagate(steps_.back());
}

// Midpoint step (VINS-Mono): w = (g0 + g1) / 2 - b_g, R1 = R0 Exp(w dt),
// a = (R0 (a0 - b_a) + R1 (a1 - b_a)) / 2, p += v dt + a dt^2 / 2, v += a dt; and the linearized
// error propagation x1 = F x0 + G n (error order of the header; rotation errors on the right).
void ImuPreintegration::Propagate(const Step& s) {
  const double dt = s.dt;
  const Eigen::Vector3d w = 0.5 * (s.gyro0 + s.gyro1) - bias_.gyro;
  const Eigen::Vector3d f0 = s.accel0 - bias_.accel, f1 = s.accel1 - bias_.accel;
  const Eigen::Quaterniond step_q = ExpSO3(w * dt);
  const Eigen::Quaterniond q1 = (deltas_.rotation * step_q).normalized();
  const Eigen::Matrix3d R0 = deltas_.rotation.toRotationMatrix(), R1 = q1.toRotationMatrix();
  const Eigen::Vector3d a = 0.5 * (R0 * f0 + R1 * f1);

  // delta_theta1 = E^T delta_theta0 - Jr(w dt) dt (db_g + n_g); the mean acceleration's error
  // da = A_th delta_theta0 + A_bg db_g + A_ba (db_a + n_a) (+ A_bg n_g).
  const Eigen::Matrix3d Et = step_q.toRotationMatrix().transpose();
  const Eigen::Matrix3d Jr_dt = RightJacobianSO3(w * dt) * dt;
  const Eigen::Matrix3d B1 = -0.5 * R1 * Hat(f1);
  const Eigen::Matrix3d A_th = -0.5 * R0 * Hat(f0) + B1 * Et;
  const Eigen::Matrix3d A_bg = -B1 * Jr_dt;
  const Eigen::Matrix3d A_ba = -0.5 * (R0 + R1);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const double h = 0.5 * dt * dt;

  Matrix15d F = Matrix15d::Identity();
  F.block<3, 3>(kImuRot, kImuRot) = Et;
  F.block<3, 3>(kImuRot, kImuBg) = -Jr_dt;
  F.block<3, 3>(kImuVel, kImuRot) = A_th * dt;
  F.block<3, 3>(kImuVel, kImuBg) = A_bg * dt;
  F.block<3, 3>(kImuVel, kImuBa) = A_ba * dt;
  F.block<3, 3>(kImuPos, kImuRot) = A_th * h;
  F.block<3, 3>(kImuPos, kImuVel) = I * dt;
  F.block<3, 3>(kImuPos, kImuBg) = A_bg * h;
  F.block<3, 3>(kImuPos, kImuBa) = A_ba * h;

  ImuNoiseJacobian G = ImuNoiseJacobian::Zero();  // noise [n_g, n_a, n_bg, n_ba]
  G.block<3, 3>(kImuRot, 0) = -Jr_dt;
  G.block<3, 3>(kImuVel, 0) = A_bg * dt;
  G.block<3, 3>(kImuVel, 3) = A_ba * dt;
  G.block<3, 3>(kImuPos, 0) = A_bg * h;
  G.block<3, 3>(kImuPos, 3) = A_ba * h;
  G.block<3, 3>(kImuBg, 6) = I;
  G.block<3, 3>(kImuBa, 9) = I;
  const ImuNoise& n = options_.noise;
  Eigen::Matrix<double, 12, 1> q;
  q << Eigen::Vector3d::Constant(n.gyro_noise_density * n.gyro_noise_density / dt),
      Eigen::Vector3d::Constant(n.accel_noise_density * n.accel_noise_density / dt),
      Eigen::Vector3d::Constant(n.gyro_random_walk * n.gyro_random_walk * dt),
      Eigen::Vector3d::Constant(n.accel_random_walk * n.accel_random_walk * dt);

  covariance_ = F * covariance_ * F.transpose() + G * q.asDiagonal() * G.transpose();
  covariance_ = 0.5 * (covariance_ + covariance_.transpose());
  jacobian_ = F * jacobian_;

  deltas_.position += deltas_.velocity * dt + a * h;
  deltas_.velocity += a * dt;
  deltas_.rotation = q1;
  duration_s_ += dt;
}

void ImuPreintegration::Reintegrate(const ImuBias& bias) {
  bias_ = bias;
  deltas_ = ImuDeltas();
  duration_s_ = 0;
  covariance_.setZero();
  jacobian_.setIdentity();
  for (const Step& s : steps_) Propagate(s);
}

bool ImuPreintegration::NeedsReintegration(const ImuBias& bias) const {
  return (bias.gyro - bias_.gyro).lpNorm<Eigen::Infinity>() > options_.reintegrate_gyro_bias_rad_s ||
         (bias.accel - bias_.accel).lpNorm<Eigen::Infinity>() > options_.reintegrate_accel_bias_m_s2;
}

bool ImuPreintegration::UpdateBias(const ImuBias& bias) {
  if (!NeedsReintegration(bias)) return false;
  Reintegrate(bias);
  return true;
}

ImuDeltas ImuPreintegration::Corrected(const ImuBias& bias) const {
  const Eigen::Vector3d dbg = bias.gyro - bias_.gyro, dba = bias.accel - bias_.accel;
  ImuDeltas out;
  out.rotation = (deltas_.rotation * ExpSO3(jacobian_.block<3, 3>(kImuRot, kImuBg) * dbg)).normalized();
  out.velocity = deltas_.velocity + jacobian_.block<3, 3>(kImuVel, kImuBg) * dbg +
                 jacobian_.block<3, 3>(kImuVel, kImuBa) * dba;
  out.position = deltas_.position + jacobian_.block<3, 3>(kImuPos, kImuBg) * dbg +
                 jacobian_.block<3, 3>(kImuPos, kImuBa) * dba;
  return out;
}

Matrix15d ImuPreintegration::SqrtInformation() const {
  SEMSLAM_CHECK_MSG(!steps_.empty(), "SqrtInformation of an empty preintegration");
  const Matrix15d info = covariance_.inverse();
  const Matrix15d sym = 0.5 * (info + info.transpose());
  return Eigen::LLT<Matrix15d>(sym).matrixU();
}

ImuSample InterpolateImu(const ImuSamples& samples, int64_t t_ns) {
  SEMSLAM_CHECK(!samples.empty() && t_ns >= samples.front().t_ns && t_ns <= samples.back().t_ns);
  auto it = std::lower_bound(samples.begin(), samples.end(), t_ns,
                             [](const ImuSample& s, int64_t t) { return s.t_ns < t; });
  if (it->t_ns == t_ns) return *it;
  const ImuSample& b = *it;
  const ImuSample& a = *(it - 1);
  const double u = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  ImuSample s;
  s.t_ns = t_ns;
  s.gyro_rad_s = (1 - u) * a.gyro_rad_s + u * b.gyro_rad_s;
  s.accel_m_s2 = (1 - u) * a.accel_m_s2 + u * b.accel_m_s2;
  return s;
}

Expected<ImuPreintegration> PreintegrateBetween(const ImuSamples& samples, int64_t t0_ns, int64_t t1_ns,
                                                const ImuPreintegrationOptions& options, const ImuBias& bias) {
  std::string error;
  if (!options.IsValid(&error)) return InvalidArgument("IMU preintegration options: " + error);
  if (t1_ns <= t0_ns)
    return FailedPrecondition("IMU preintegration interval [" + std::to_string(t0_ns) + ", " + std::to_string(t1_ns) +
                              "] ns is empty");
  if (samples.empty() || samples.front().t_ns > t0_ns || samples.back().t_ns < t1_ns)
    return FailedPrecondition("IMU samples do not cover [" + std::to_string(t0_ns) + ", " + std::to_string(t1_ns) +
                              "] ns");
  ImuPreintegration pre(options, bias);
  ImuSample prev = InterpolateImu(samples, t0_ns);
  auto it = std::upper_bound(samples.begin(), samples.end(), t0_ns,
                             [](int64_t t, const ImuSample& s) { return t < s.t_ns; });
  for (;; ++it) {
    const bool last = it == samples.end() || it->t_ns >= t1_ns;
    const ImuSample cur = last ? InterpolateImu(samples, t1_ns) : *it;
    pre.Integrate(1e-9 * static_cast<double>(cur.t_ns - prev.t_ns), prev.gyro_rad_s, prev.accel_m_s2, cur.gyro_rad_s,
                  cur.accel_m_s2);
    prev = cur;
    if (last) break;
  }
  return pre;
}

ImuState PredictImuState(const ImuPreintegration& pre, const ImuState& i, const Eigen::Vector3d& g) {
  const ImuDeltas d = pre.Corrected(i.bias);
  const double dt = pre.duration_s();
  const Eigen::Quaterniond& Ri = i.world_from_imu.rotation;
  ImuState j;
  j.world_from_imu.rotation = (Ri * d.rotation).normalized();
  j.world_from_imu.translation =
      i.world_from_imu.translation + i.velocity_world * dt + 0.5 * g * dt * dt + Ri * d.position;
  j.velocity_world = i.velocity_world + g * dt + Ri * d.velocity;
  j.bias = i.bias;
  return j;
}

Vector15d ImuResidual(const ImuPreintegration& pre, const ImuState& si, const ImuState& sj, const Eigen::Vector3d& g,
                      ImuResidualJacobians* jac) {
  const ImuDeltas d = pre.Corrected(si.bias);
  const double dt = pre.duration_s();
  const Eigen::Matrix3d Ri = si.world_from_imu.rotation.toRotationMatrix();
  const Eigen::Matrix3d Rj = sj.world_from_imu.rotation.toRotationMatrix();
  const Eigen::Matrix3d RiT = Ri.transpose();
  const Eigen::Vector3d& pi = si.world_from_imu.translation;
  const Eigen::Vector3d& pj = sj.world_from_imu.translation;
  const Eigen::Vector3d u = sj.velocity_world - si.velocity_world - g * dt;
  const Eigen::Vector3d w = pj - pi - si.velocity_world * dt - 0.5 * g * dt * dt;
  const Eigen::Quaterniond E = d.rotation.conjugate() * si.world_from_imu.rotation.conjugate() *
                               sj.world_from_imu.rotation;
  Vector15d r;
  r.segment<3>(kImuRot) = LogSO3(E);
  r.segment<3>(kImuVel) = RiT * u - d.velocity;
  r.segment<3>(kImuPos) = RiT * w - d.position;
  r.segment<3>(kImuBg) = sj.bias.gyro - si.bias.gyro;
  r.segment<3>(kImuBa) = sj.bias.accel - si.bias.accel;
  if (jac == nullptr) return r;

  const Matrix15d& J = pre.jacobian();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d Jr_inv = RightJacobianInverseSO3(r.segment<3>(kImuRot));
  const Eigen::Vector3d dbg = si.bias.gyro - pre.linearization_bias().gyro;
  const Eigen::Matrix3d J_R_bg = J.block<3, 3>(kImuRot, kImuBg);
  jac->pose_i.setZero();
  jac->pose_j.setZero();
  jac->speed_bias_i.setZero();
  jac->speed_bias_j.setZero();
  // Pose tangent [dt; dphi].
  jac->pose_i.block<3, 3>(kImuRot, 3) = -Jr_inv * Rj.transpose() * Ri;
  jac->pose_i.block<3, 3>(kImuVel, 3) = Hat(RiT * u);
  jac->pose_i.block<3, 3>(kImuPos, 0) = -RiT;
  jac->pose_i.block<3, 3>(kImuPos, 3) = Hat(RiT * w);
  jac->pose_j.block<3, 3>(kImuRot, 3) = Jr_inv;
  jac->pose_j.block<3, 3>(kImuPos, 0) = RiT;
  // Speed-bias tangent [dv; db_g; db_a].
  jac->speed_bias_i.block<3, 3>(kImuRot, 3) =
      -Jr_inv * E.toRotationMatrix().transpose() * RightJacobianSO3(J_R_bg * dbg) * J_R_bg;
  jac->speed_bias_i.block<3, 3>(kImuVel, 0) = -RiT;
  jac->speed_bias_i.block<3, 3>(kImuVel, 3) = -J.block<3, 3>(kImuVel, kImuBg);
  jac->speed_bias_i.block<3, 3>(kImuVel, 6) = -J.block<3, 3>(kImuVel, kImuBa);
  jac->speed_bias_i.block<3, 3>(kImuPos, 0) = -RiT * dt;
  jac->speed_bias_i.block<3, 3>(kImuPos, 3) = -J.block<3, 3>(kImuPos, kImuBg);
  jac->speed_bias_i.block<3, 3>(kImuPos, 6) = -J.block<3, 3>(kImuPos, kImuBa);
  jac->speed_bias_i.block<3, 3>(kImuBg, 3) = -I;
  jac->speed_bias_i.block<3, 3>(kImuBa, 6) = -I;
  jac->speed_bias_j.block<3, 3>(kImuVel, 0) = RiT;
  jac->speed_bias_j.block<3, 3>(kImuBg, 3) = I;
  jac->speed_bias_j.block<3, 3>(kImuBa, 6) = I;
  return r;
}

}  // namespace semslam::vio
