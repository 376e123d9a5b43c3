// IMU preintegration and the IMU factor (libs/vio imu_preintegration.h, src/window_factors.h)
// against the synthetic generator's exact IMU: the pose spline of libs/synth, whose analytic
// derivatives give the measurements and the true relative motion.
#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "semslam/core/so3.h"
#include "semslam/synth/imu_synth.h"
#include "semslam/synth/spline.h"
#include "semslam/vio/imu_initialization.h"
#include "semslam/vio/imu_preintegration.h"
#include "window_factors.h"

namespace semslam::vio {
namespace {

constexpr int64_t kSecond = 1000000000;
const Eigen::Vector3d kGravity(0, 0, -9.81);

// A 2.5 s spline with motion on every axis (metres, radians).
synth::PoseSpline TestSpline() {
  std::vector<synth::Waypoint> wps(6);
  const double xs[6] = {0, 0.4, 0.9, 1.1, 1.6, 2.0}, ys[6] = {0, 0.3, -0.2, 0.1, 0.5, 0.2},
               zs[6] = {1, 1.2, 0.9, 1.3, 1.0, 1.1};
  const double yaw[6] = {0, 0.5, 1.1, 0.7, 1.5, 1.2}, pitch[6] = {0, 0.2, -0.15, 0.1, 0.25, 0},
               roll[6] = {0, -0.1, 0.2, 0.3, -0.2, 0.1};
  for (int k = 0; k < 6; ++k) {
    wps[k].position = Eigen::Vector3d(xs[k], ys[k], zs[k]);
    wps[k].yaw = yaw[k];
    wps[k].pitch = pitch[k];
    wps[k].roll = roll[k];
  }
  auto s = synth::PoseSpline::Through(0, kSecond / 2, wps);
  EXPECT_TRUE(s.ok());
  return *s;
}

// Exact (noise-free) IMU of the spline at rate_hz over [t0, t1], plus an optional constant bias.
ImuSamples ExactImu(const synth::PoseSpline& spline, int64_t t0, int64_t t1, double rate_hz,
                    const ImuBias& bias = {}) {
  synth::ImuSynthOptions o;
  o.rate_hz = rate_hz;
  o.noise = false;
  o.gravity_m_s2 = -kGravity.z();
  auto imu = synth::SynthesizeImu(spline, synth::ImuStamps(0, t0, t1, rate_hz), o, 1).samples;
  for (auto& s : imu) {
    s.gyro_rad_s += bias.gyro;
    s.accel_m_s2 += bias.accel;
  }
  return imu;
}

ImuState TruthState(const synth::PoseSpline& spline, int64_t t) {
  const synth::PoseState p = spline.Evaluate(t);
  ImuState s;
  s.world_from_imu = p.world_from_body;
  s.velocity_world = p.velocity_world;
  return s;
}

ImuPreintegrationOptions TestOptions() { return ImuPreintegrationOptions(); }  // EuRoC densities

ImuPreintegration Preintegrate(const ImuSamples& imu, int64_t t0, int64_t t1, const ImuBias& bias = {},
                               const ImuPreintegrationOptions& o = TestOptions()) {
  auto pre = PreintegrateBetween(imu, t0, t1, o, bias);
  EXPECT_TRUE(pre.ok()) << pre.status().message();
  return *pre;
}

// Errors of deltas against reference deltas: rotation angle, velocity, position.
Eigen::Vector3d DeltaErrors(const ImuDeltas& a, const ImuDeltas& b) {
  return Eigen::Vector3d(RotationAngle(a.rotation.conjugate() * b.rotation), (a.velocity - b.velocity).norm(),
                         (a.position - b.position).norm());
}

// The spline's true deltas between t0 and t1.
ImuDeltas TruthDeltas(const synth::PoseSpline& spline, int64_t t0, int64_t t1) {
  const ImuState i = TruthState(spline, t0), j = TruthState(spline, t1);
  const double dt = 1e-9 * static_cast<double>(t1 - t0);
  const Eigen::Quaterniond& Ri = i.world_from_imu.rotation;
  ImuDeltas d;
  d.rotation = Ri.conjugate() * j.world_from_imu.rotation;
  d.velocity = Ri.conjugate() * (j.velocity_world - i.velocity_world - kGravity * dt);
  d.position = Ri.conjugate() * (j.world_from_imu.translation - i.world_from_imu.translation -
                                 i.velocity_world * dt - 0.5 * kGravity * dt * dt);
  return d;
}

TEST(ImuPreintegration, OptionsIsValidNamesTheField) {
  ImuPreintegrationOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.noise.accel_random_walk = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("accel_random_walk"), std::string::npos) << error;
  o = ImuPreintegrationOptions();
  o.reintegrate_gyro_bias_rad_s = std::nan("");
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("reintegrate_gyro_bias_rad_s"), std::string::npos) << error;
  auto pre = PreintegrateBetween(ImuSamples(2), 0, 1, o, {});
  EXPECT_EQ(pre.status().code(), StatusCode::kInvalidArgument);
}

TEST(ImuPreintegration, FailsWhenSamplesDoNotCoverTheInterval) {
  const auto spline = TestSpline();
  const ImuSamples imu = ExactImu(spline, kSecond / 2, kSecond, 200);
  EXPECT_EQ(PreintegrateBetween(imu, kSecond / 4, kSecond, TestOptions(), {}).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(PreintegrateBetween(imu, kSecond / 2, kSecond + 1, TestOptions(), {}).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(PreintegrateBetween(imu, kSecond, kSecond, TestOptions(), {}).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(PreintegrateBetween({}, 0, kSecond, TestOptions(), {}).status().code(), StatusCode::kFailedPrecondition);
}

// Fine integration of the exact IMU reaches the spline's relative motion to 1e-6 (rad, m/s, m);
// the interval ends between samples, so the interpolated end measurements are exercised.
TEST(ImuPreintegration, FineIntegrationOfExactImuMatchesTheSpline) {
  const auto spline = TestSpline();
  const int64_t t0 = 600000000 + 37, t1 = 1400000000 - 11;
  const ImuSamples imu = ExactImu(spline, t0 - kSecond / 10, t1 + kSecond / 10, 10000);
  const ImuPreintegration pre = Preintegrate(imu, t0, t1);
  EXPECT_NEAR(pre.duration_s(), 1e-9 * static_cast<double>(t1 - t0), 1e-12);
  const Eigen::Vector3d e = DeltaErrors(pre.deltas(), TruthDeltas(spline, t0, t1));
  EXPECT_LT(e[0], 1e-6);
  EXPECT_LT(e[1], 1e-6);
  EXPECT_LT(e[2], 1e-6);
  // The prediction from the true state i is the true state j.
  const ImuState j = PredictImuState(pre, TruthState(spline, t0), kGravity);
  const ImuState jt = TruthState(spline, t1);
  EXPECT_LT(RotationDistanceRad(j.world_from_imu, jt.world_from_imu), 1e-6);
  EXPECT_LT((j.velocity_world - jt.velocity_world).norm(), 1e-6);
  EXPECT_LT((j.world_from_imu.translation - jt.world_from_imu.translation).norm(), 1e-6);
  // The motion is not trivial.
  EXPECT_GT(RotationAngle(pre.deltas().rotation), 0.3);
  EXPECT_GT(pre.deltas().position.norm(), 0.5);
}

// The midpoint rule is second order: halving the step quarters the error.
TEST(ImuPreintegration, MidpointRuleIsSecondOrder) {
  const auto spline = TestSpline();
  const int64_t t0 = 500000000, t1 = 1500000000;
  const ImuDeltas truth = TruthDeltas(spline, t0, t1);
  const Eigen::Vector3d e1 = DeltaErrors(Preintegrate(ExactImu(spline, t0, t1, 200), t0, t1).deltas(), truth);
  const Eigen::Vector3d e2 = DeltaErrors(Preintegrate(ExactImu(spline, t0, t1, 400), t0, t1).deltas(), truth);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(e1[k] / e2[k], 3.0) << k << ": " << e1[k] << " " << e2[k];
    EXPECT_LT(e1[k] / e2[k], 5.0) << k << ": " << e1[k] << " " << e2[k];
  }
}

// Biased measurements preintegrated with the true bias give the spline's deltas.
TEST(ImuPreintegration, KnownBiasIsRemoved) {
  const auto spline = TestSpline();
  const int64_t t0 = 500000000, t1 = 1500000000;
  ImuBias b;
  b.gyro = Eigen::Vector3d(0.01, -0.02, 0.015);
  b.accel = Eigen::Vector3d(-0.1, 0.05, 0.2);
  const ImuSamples imu = ExactImu(spline, t0, t1, 5000, b);
  const Eigen::Vector3d e = DeltaErrors(Preintegrate(imu, t0, t1, b).deltas(), TruthDeltas(spline, t0, t1));
  EXPECT_LT(e.maxCoeff(), 1e-5);
  const Eigen::Vector3d e0 = DeltaErrors(Preintegrate(imu, t0, t1).deltas(), TruthDeltas(spline, t0, t1));
  EXPECT_GT(e0.minCoeff(), 1e-3);
}

// The first-order bias correction agrees with re-integration to second order in the bias change:
// its error shrinks by ~4 when the change halves, and is far below the uncorrected error.
TEST(ImuPreintegration, FirstOrderBiasUpdateMatchesReintegration) {
  const auto spline = TestSpline();
  const int64_t t0 = 400000000, t1 = 1600000000;
  const ImuSamples imu = ExactImu(spline, t0, t1, 200);
  ImuBias lin;
  lin.gyro = Eigen::Vector3d(0.002, -0.001, 0.003);
  lin.accel = Eigen::Vector3d(0.02, 0.01, -0.03);
  const ImuPreintegration pre = Preintegrate(imu, t0, t1, lin);
  const Eigen::Vector3d dir_g(0.6, -0.8, 0.5), dir_a(-0.4, 0.7, 0.9);
  double prev[3] = {0, 0, 0};
  for (const double eps : {0.02, 0.01, 0.005}) {
    ImuBias b = lin;
    b.gyro += eps * dir_g;
    b.accel += 10 * eps * dir_a;
    const ImuDeltas re = Preintegrate(imu, t0, t1, b).deltas();
    const Eigen::Vector3d err = DeltaErrors(pre.Corrected(b), re);
    const Eigen::Vector3d uncorrected = DeltaErrors(pre.deltas(), re);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(err[k], 0.02 * uncorrected[k]) << "eps " << eps << " component " << k;
      if (prev[k] > 0) {
        EXPECT_GT(prev[k] / err[k], 3.0) << "eps " << eps << " component " << k;
        EXPECT_LT(prev[k] / err[k], 5.0) << "eps " << eps << " component " << k;
      }
      prev[k] = err[k];
    }
  }
}

TEST(ImuPreintegration, UpdateBiasReintegratesBeyondThreshold) {
  const auto spline = TestSpline();
  const ImuSamples imu = ExactImu(spline, 0, kSecond, 200);
  ImuPreintegration pre = Preintegrate(imu, kSecond / 4, kSecond / 2);
  ImuBias small;
  small.gyro = Eigen::Vector3d(0.005, 0, 0);
  small.accel = Eigen::Vector3d(0, 0.05, 0);
  EXPECT_FALSE(pre.NeedsReintegration(small));
  EXPECT_FALSE(pre.UpdateBias(small));
  EXPECT_EQ(pre.linearization_bias().gyro, Eigen::Vector3d::Zero());
  ImuBias big = small;
  big.accel.y() = 0.2;
  EXPECT_TRUE(pre.UpdateBias(big));
  EXPECT_EQ(pre.linearization_bias().accel, big.accel);
  const ImuPreintegration direct = Preintegrate(imu, kSecond / 4, kSecond / 2, big);
  EXPECT_LT(DeltaErrors(pre.deltas(), direct.deltas()).maxCoeff(), 1e-12);
  EXPECT_LT((pre.covariance() - direct.covariance()).norm(), 1e-12 * direct.covariance().norm());
}

// Monte-Carlo errors of the 15-entry state against the noise-free preintegration (fixed seed).
// per_sample: white noise on every sample and a bias walk per sample, as the generator draws
// them; else the discrete model the covariance propagation assumes (one gyro / accel noise draw
// per midpoint step, biases constant within a step and walking between steps).
struct ImuMonteCarlo {
  Matrix15d predicted, sample;
};

ImuMonteCarlo RunImuMonteCarlo(bool per_sample, int runs) {
  const auto spline = TestSpline();
  const double rate = 100, dt = 1.0 / rate;
  const int64_t t0 = kSecond / 2, t1 = kSecond;
  const ImuSamples clean = ExactImu(spline, t0, t1, rate);
  ImuPreintegrationOptions o;
  o.noise.gyro_random_walk = 2e-3;  // large enough for the bias walk to show in the deltas
  o.noise.accel_random_walk = 2e-2;
  const ImuPreintegration ref = Preintegrate(clean, t0, t1, {}, o);
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  auto draw = [&](double sigma) { return Eigen::Vector3d(sigma * n01(rng), sigma * n01(rng), sigma * n01(rng)); };
  const double sg = o.noise.gyro_noise_density / std::sqrt(dt), sa = o.noise.accel_noise_density / std::sqrt(dt);
  const double sbg = o.noise.gyro_random_walk * std::sqrt(dt), sba = o.noise.accel_random_walk * std::sqrt(dt);
  Eigen::MatrixXd errors(15, runs);
  for (int r = 0; r < runs; ++r) {
    ImuPreintegration pre(o, {});
    Eigen::Vector3d bg = Eigen::Vector3d::Zero(), ba = Eigen::Vector3d::Zero();
    Eigen::Vector3d ng1 = draw(sg), na1 = draw(sa);
    for (size_t k = 0; k + 1 < clean.size(); ++k) {
      const ImuSample &a = clean[k], &b = clean[k + 1];
      const Eigen::Vector3d ng0 = per_sample ? ng1 : draw(sg), na0 = per_sample ? na1 : draw(sa);
      const Eigen::Vector3d bg0 = bg, ba0 = ba;
      bg += draw(sbg);
      ba += draw(sba);
      ng1 = per_sample ? draw(sg) : ng0;
      na1 = per_sample ? draw(sa) : na0;
      pre.Integrate(dt, a.gyro_rad_s + bg0 + ng0, a.accel_m_s2 + ba0 + na0, b.gyro_rad_s + (per_sample ? bg : bg0) + ng1,
                    b.accel_m_s2 + (per_sample ? ba : ba0) + na1);
    }
    const ImuDeltas& d = pre.deltas();
    // The error state of the header: truth (the noise-free deltas, true bias bg / ba) relative to
    // the estimate (the deltas of the noisy measurements at the linearization bias 0).
    errors.col(r).segment<3>(kImuRot) = LogSO3(d.rotation.conjugate() * ref.deltas().rotation);
    errors.col(r).segment<3>(kImuVel) = ref.deltas().velocity - d.velocity;
    errors.col(r).segment<3>(kImuPos) = ref.deltas().position - d.position;
    errors.col(r).segment<3>(kImuBg) = bg;
    errors.col(r).segment<3>(kImuBa) = ba;
  }
  return {ref.covariance(), errors * errors.transpose() / runs};
}

// The propagated 15x15 covariance against Monte-Carlo runs of its own discrete noise model:
// whitened by the prediction, the sample covariance is the identity up to sampling error (about
// 0.07 on a unit variance, 0.05 on a correlation with 400 runs).
TEST(ImuPreintegration, CovarianceMatchesMonteCarloOfItsNoiseModel) {
  const ImuMonteCarlo mc = RunImuMonteCarlo(/*per_sample=*/false, 400);
  const Matrix15d S = Eigen::LLT<Matrix15d>(mc.predicted.inverse()).matrixU();
  const Matrix15d white = S * mc.sample * S.transpose();
  EXPECT_LT((white - Matrix15d::Identity()).cwiseAbs().maxCoeff(), 0.35) << white;
  // Velocity errors are correlated with rotation errors (gravity in the specific force).
  EXPECT_GT(std::abs(mc.predicted(kImuVel, kImuRot + 1)) + std::abs(mc.predicted(kImuVel + 1, kImuRot)), 0);
}

// With noise drawn per sample, as the generator and real sensors have it (a sample's noise is
// shared by the two steps around it), the per-entry variances still match within sampling error.
TEST(ImuPreintegration, CovarianceMatchesMonteCarloOfPerSampleNoise) {
  const ImuMonteCarlo mc = RunImuMonteCarlo(/*per_sample=*/true, 400);
  for (int k = 0; k < 15; ++k) {
    const double ratio = mc.sample(k, k) / mc.predicted(k, k);
    EXPECT_GT(ratio, 0.75) << k;
    EXPECT_LT(ratio, 1.33) << k;
  }
}

// ---- IMU factor ----

// Central differences of a function of a tangent vector.
template <int N, typename F>
Eigen::Matrix<double, 15, N> NumericJacobian(F f, double h = 1e-6) {
  Eigen::Matrix<double, 15, N> J;
  for (int k = 0; k < N; ++k) {
    Eigen::Matrix<double, N, 1> d = Eigen::Matrix<double, N, 1>::Zero();
    d[k] = h;
    J.col(k) = (f(d) - f(-d)) / (2 * h);
  }
  return J;
}

ImuState Perturbed(const ImuState& s, const Vector6d& dpose, const Eigen::Matrix<double, 9, 1>& dsb) {
  ImuState o = s;
  o.world_from_imu.translation += dpose.head<3>();
  o.world_from_imu.rotation = (s.world_from_imu.rotation * ExpSO3(dpose.tail<3>())).normalized();
  o.velocity_world += dsb.head<3>();
  o.bias.gyro += dsb.segment<3>(3);
  o.bias.accel += dsb.tail<3>();
  return o;
}

// Two states away from the preintegration's prediction (non-zero residual in every block) and a
// bias of i away from the linearization bias (so the bias Jacobians' correction terms matter).
struct FactorCase {
  ImuPreintegration pre;
  ImuState i, j;
};

FactorCase MakeFactorCase() {
  const auto spline = TestSpline();
  const int64_t t0 = 600000000, t1 = 900000000;
  ImuBias lin;
  lin.gyro = Eigen::Vector3d(0.01, 0.02, -0.01);
  lin.accel = Eigen::Vector3d(0.1, -0.1, 0.05);
  FactorCase c{Preintegrate(ExactImu(spline, t0, t1, 200), t0, t1, lin), TruthState(spline, t0),
               TruthState(spline, t1)};
  Vector6d dp;
  dp << 0.05, -0.02, 0.03, 0.1, -0.05, 0.08;
  Eigen::Matrix<double, 9, 1> ds;
  ds << 0.1, 0.05, -0.08, 0.004, -0.003, 0.006, 0.03, -0.02, 0.04;
  c.i = Perturbed(c.i, Vector6d::Zero(), ds);
  c.j = Perturbed(c.j, dp, -0.5 * ds);
  return c;
}

TEST(ImuFactor, ResidualVanishesAtTheTruth) {
  const auto spline = TestSpline();
  const int64_t t0 = 600000000, t1 = 1200000000;
  const ImuPreintegration pre = Preintegrate(ExactImu(spline, t0, t1, 10000), t0, t1);
  const Vector15d r = ImuResidual(pre, TruthState(spline, t0), TruthState(spline, t1), kGravity);
  EXPECT_LT(r.lpNorm<Eigen::Infinity>(), 1e-6) << r.transpose();
  const Vector15d rp = ImuResidual(pre, TruthState(spline, t0), PredictImuState(pre, TruthState(spline, t0), kGravity),
                                   kGravity);
  EXPECT_LT(rp.lpNorm<Eigen::Infinity>(), 1e-12) << rp.transpose();
}

TEST(ImuFactor, AnalyticJacobiansMatchCentralDifferences) {
  const FactorCase c = MakeFactorCase();
  ImuResidualJacobians J;
  const Vector15d r = ImuResidual(c.pre, c.i, c.j, kGravity, &J);
  ASSERT_GT(r.segment<3>(kImuRot).norm(), 0.05);
  using V6 = Eigen::Matrix<double, 6, 1>;
  using V9 = Eigen::Matrix<double, 9, 1>;
  const V9 z9 = V9::Zero();
  const V6 z6 = V6::Zero();
  const auto num_pi = NumericJacobian<6>([&](const V6& d) { return ImuResidual(c.pre, Perturbed(c.i, d, z9), c.j, kGravity); });
  const auto num_pj = NumericJacobian<6>([&](const V6& d) { return ImuResidual(c.pre, c.i, Perturbed(c.j, d, z9), kGravity); });
  const auto num_si = NumericJacobian<9>([&](const V9& d) { return ImuResidual(c.pre, Perturbed(c.i, z6, d), c.j, kGravity); });
  const auto num_sj = NumericJacobian<9>([&](const V9& d) { return ImuResidual(c.pre, c.i, Perturbed(c.j, z6, d), kGravity); });
  EXPECT_LT((J.pose_i - num_pi).cwiseAbs().maxCoeff(), 1e-6) << J.pose_i - num_pi;
  EXPECT_LT((J.pose_j - num_pj).cwiseAbs().maxCoeff(), 1e-6) << J.pose_j - num_pj;
  EXPECT_LT((J.speed_bias_i - num_si).cwiseAbs().maxCoeff(), 1e-6) << J.speed_bias_i - num_si;
  EXPECT_LT((J.speed_bias_j - num_sj).cwiseAbs().maxCoeff(), 1e-6) << J.speed_bias_j - num_sj;
}

// The Ceres cost on camera poses (with a camera-IMU extrinsic): whitened residual equals
// SqrtInformation * ImuResidual of the IMU poses, and its Jacobians (tangent = the first six
// ambient columns of a pose block, PoseManifold) match central differences through the manifold.
TEST(ImuFactor, CeresCostJacobiansMatchNumericOnTheManifold) {
  const FactorCase c = MakeFactorCase();
  const Rigid3d imu_from_cam(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -1, 0.2).normalized())),
                             Eigen::Vector3d(0.05, -0.02, 0.1));
  internal::ImuCost cost(c.pre, kGravity, imu_from_cam);
  std::array<std::vector<double>, 4> x;
  const internal::Pose7 pi = internal::ToArray(c.i.world_from_imu * imu_from_cam);
  const internal::Pose7 pj = internal::ToArray(c.j.world_from_imu * imu_from_cam);
  x[0].assign(pi.begin(), pi.end());
  x[2].assign(pj.begin(), pj.end());
  for (const auto* s : {&c.i, &c.j}) {
    std::vector<double>& sb = x[s == &c.i ? 1 : 3];
    sb = {s->velocity_world.x(), s->velocity_world.y(), s->velocity_world.z(), s->bias.gyro.x(), s->bias.gyro.y(),
          s->bias.gyro.z(), s->bias.accel.x(), s->bias.accel.y(), s->bias.accel.z()};
  }
  auto evaluate = [&](const std::array<std::vector<double>, 4>& v, double** jac) {
    const double* params[4] = {v[0].data(), v[1].data(), v[2].data(), v[3].data()};
    Vector15d r;
    EXPECT_TRUE(cost.Evaluate(params, r.data(), jac));
    return r;
  };
  std::array<std::vector<double>, 4> jac = {std::vector<double>(15 * 7), std::vector<double>(15 * 9),
                                            std::vector<double>(15 * 7), std::vector<double>(15 * 9)};
  double* jp[4] = {jac[0].data(), jac[1].data(), jac[2].data(), jac[3].data()};
  const Vector15d r = evaluate(x, jp);
  const Vector15d expected = c.pre.SqrtInformation() * ImuResidual(c.pre, c.i, c.j, kGravity);
  EXPECT_LT((r - expected).cwiseAbs().maxCoeff(), 1e-6 * expected.cwiseAbs().maxCoeff());
  internal::PoseManifold manifold;
  const double h = 1e-7;
  for (int b = 0; b < 4; ++b) {
    const bool pose = b % 2 == 0;
    const int tangent = pose ? 6 : 9, ambient = pose ? 7 : 9;
    Eigen::Map<const Eigen::Matrix<double, 15, Eigen::Dynamic, Eigen::RowMajor>> A(jac[b].data(), 15, ambient);
    double max_err = 0, max_val = 0;
    for (int k = 0; k < tangent; ++k) {
      auto plus = x, minus = x;
      std::vector<double> d(static_cast<size_t>(tangent), 0.0);
      d[static_cast<size_t>(k)] = h;
      if (pose) {
        manifold.Plus(x[b].data(), d.data(), plus[b].data());
        d[static_cast<size_t>(k)] = -h;
        manifold.Plus(x[b].data(), d.data(), minus[b].data());
      } else {
        plus[b][static_cast<size_t>(k)] += h;
        minus[b][static_cast<size_t>(k)] -= h;
      }
      const Vector15d num = (evaluate(plus, nullptr) - evaluate(minus, nullptr)) / (2 * h);
      max_err = std::max(max_err, (A.col(k) - num).cwiseAbs().maxCoeff());
      max_val = std::max(max_val, num.cwiseAbs().maxCoeff());
    }
    if (pose) {
      EXPECT_EQ(A.col(6).cwiseAbs().maxCoeff(), 0.0);
    }
    EXPECT_LT(max_err, 1e-5 * max_val) << "block " << b;
  }
}

// ---- Depth-aided initialization ----

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

struct InitCase {
  std::vector<Rigid3d> world_from_cam;  // in the odometry's world frame (not gravity-aligned)
  std::vector<ImuPreintegration> pre;
  Rigid3d imu_from_cam;
  Eigen::Vector3d gravity_vo, gyro_bias;
  std::vector<Eigen::Vector3d> velocities_vo;
};

// Keyframes every 0.2 s over [0.2, 2.2] s of `spline`; the generator's noisy IMU (EuRoC densities,
// random-walking biases, seed 3) plus a constant gyroscope bias; the keyframe poses as an
// odometry would give them: metric, in a world frame rotated and shifted from the true one.
InitCase MakeInitCase(const synth::PoseSpline& spline, const Eigen::Vector3d& gyro_bias,
                      int64_t spacing_ns = 200000000LL, int intervals = 10) {
  InitCase c;
  c.imu_from_cam = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(1.2, Eigen::Vector3d(1, 0.2, -0.3).normalized())),
                           Eigen::Vector3d(0.03, 0.01, -0.02));
  const Rigid3d vo_from_world(Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d(0.2, 1, 0.4).normalized())),
                              Eigen::Vector3d(1, -2, 0.5));
  synth::ImuSynthOptions o;
  o.initial_gyro_bias_sigma = 0;  // the constant bias below instead
  const std::vector<int64_t> stamps = synth::ImuStamps(0, 0, spline.end_ns(), o.rate_hz);
  synth::SynthesizedImu imu = synth::SynthesizeImu(spline, stamps, o, 3);
  for (auto& s : imu.samples) s.gyro_rad_s += gyro_bias;
  c.gravity_vo = vo_from_world.rotation * kGravity;
  c.gyro_bias = gyro_bias;
  std::vector<int64_t> kf;
  for (int k = 0; k <= intervals; ++k) kf.push_back(200000000LL + spacing_ns * k);
  for (size_t k = 0; k < kf.size(); ++k) {
    const synth::PoseState st = spline.Evaluate(kf[k]);
    c.world_from_cam.push_back(vo_from_world * st.world_from_body * c.imu_from_cam);
    c.velocities_vo.push_back(vo_from_world.rotation * st.velocity_world);
    if (k + 1 < kf.size()) c.pre.push_back(Preintegrate(imu.samples, kf[k], kf[k + 1]));
  }
  return c;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}

TEST(ImuInitialization, RecoversGravityGyroBiasAndVelocities) {
  const Eigen::Vector3d bg(0.012, -0.018, 0.009);
  InitCase c = MakeInitCase(TestSpline(), bg);
  const ImuInitializationResult r = InitializeVisualInertial(c.world_from_cam, &c.pre, c.imu_from_cam);
  ASSERT_TRUE(r.success) << r.reason;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_LT(AngleDeg(r.gravity_world, c.gravity_vo), 1.0) << r.gravity_world.transpose();
  EXPECT_NEAR(r.gravity_world.norm(), 9.81, 1e-9);
  EXPECT_LT((r.gyro_bias - bg).norm(), 0.1 * bg.norm()) << r.gyro_bias.transpose();
  ASSERT_EQ(r.velocities_world.size(), c.velocities_vo.size());
  for (size_t k = 0; k < c.velocities_vo.size(); ++k)
    EXPECT_LT((r.velocities_world[k] - c.velocities_vo[k]).norm(), 0.05) << k;
  EXPECT_NEAR(r.unconstrained_gravity_m_s2, 9.81, 0.5);
  // The preintegrations were re-integrated at the estimated gyroscope bias.
  EXPECT_EQ(c.pre.front().linearization_bias().gyro, r.gyro_bias);
  EXPECT_GT(r.rotation_deg, 10.0);
  EXPECT_GT(r.accel_std_m_s2, 0.1);
}

// Gyroscope bias error of the initialization over `intervals` keyframes 33 ms apart (every frame a
// keyframe, as a fast-moving window makes them) whose rotations carry 0.1 deg of visual noise.
double ShortWindowGyroBiasError(int intervals, double prior_sigma_rad_s) {
  const Eigen::Vector3d bg(0.002, -0.001, 0.0015);
  InitCase c = MakeInitCase(TestSpline(), bg, 33333333LL, intervals);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1 * 3.14159265358979323846 / 180.0 / std::sqrt(3.0));
  for (auto& T : c.world_from_cam) {
    const Eigen::Vector3d w(noise(rng), noise(rng), noise(rng));
    T.rotation = (T.rotation * ExpSO3(w)).normalized();
  }
  ImuInitializationOptions o;
  o.min_rotation_deg = 0;  // about the bias, not the excitation checks
  o.min_accel_std_m_s2 = 0;
  o.max_gravity_norm_error = 10;
  o.gyro_bias_prior_sigma_rad_s = prior_sigma_rad_s;
  return (InitializeVisualInertial(c.world_from_cam, &c.pre, c.imu_from_cam, o).gyro_bias - bg).norm();
}

// Over 0.27 s without a prior the rotations' noise is fitted as bias; the prior makes the error
// smaller, and 1 s of keyframes with the prior (what odometry waits for:
// OdometryImuOptions::init_min_duration_s) less than half the unregularized short window's.
TEST(ImuInitialization, GyroBiasPriorAndALongerWindowTameRotationNoise) {
  const double loose_short = ShortWindowGyroBiasError(8, 1e6);
  const double prior_short = ShortWindowGyroBiasError(8, 0.02);
  const double prior_long = ShortWindowGyroBiasError(30, 0.02);
  EXPECT_LT(prior_short, loose_short);
  EXPECT_LT(prior_long, 0.5 * loose_short) << loose_short << " " << prior_short << " " << prior_long;
}

TEST(ImuInitialization, FailsWithoutRotationOrAccelerationExcitation) {
  // Translation along a curve, no rotation.
  std::vector<synth::Waypoint> wps(6);
  for (int k = 0; k < 6; ++k) wps[k].position = Eigen::Vector3d(0.3 * k, 0.2 * std::sin(k), 1 + 0.1 * (k % 2));
  auto still = synth::PoseSpline::Through(0, kSecond / 2, wps);
  ASSERT_TRUE(still.ok());
  InitCase a = MakeInitCase(*still, Eigen::Vector3d(0.01, 0, 0));
  const ImuInitializationResult ra = InitializeVisualInertial(a.world_from_cam, &a.pre, a.imu_from_cam);
  EXPECT_FALSE(ra.success);
  EXPECT_NE(ra.reason.find("not enough rotation"), std::string::npos) << ra.reason;
  // Constant velocity (collinear, evenly spaced waypoints) while rotating.
  for (int k = 0; k < 6; ++k) {
    wps[k].position = Eigen::Vector3d(0.3 * k, -0.1 * k, 1);
    wps[k].yaw = 0.3 * std::sin(1.3 * k);
    wps[k].pitch = 0.2 * std::cos(k);
  }
  auto uniform = synth::PoseSpline::Through(0, kSecond / 2, wps);
  ASSERT_TRUE(uniform.ok());
  InitCase b = MakeInitCase(*uniform, Eigen::Vector3d(0.01, 0, 0));
  const ImuInitializationResult rb = InitializeVisualInertial(b.world_from_cam, &b.pre, b.imu_from_cam);
  EXPECT_FALSE(rb.success);
  EXPECT_NE(rb.reason.find("not enough acceleration"), std::string::npos) << rb.reason;
  // Too few keyframes.
  std::vector<Rigid3d> two(a.world_from_cam.begin(), a.world_from_cam.begin() + 2);
  std::vector<ImuPreintegration> one(a.pre.begin(), a.pre.begin() + 1);
  EXPECT_NE(InitializeVisualInertial(two, &one, a.imu_from_cam).reason.find("at least 3 keyframes"),
            std::string::npos);
}

TEST(ImuInitialization, OptionsIsValid) {
  ImuInitializationOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.gravity_m_s2 = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("gravity_m_s2"), std::string::npos);
  o = ImuInitializationOptions();
  o.gyro_bias_iterations = 0;
  EXPECT_FALSE(o.IsValid(&error));
}

}  // namespace
}  // namespace semslam::vio

