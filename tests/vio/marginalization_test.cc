// The generic marginalization (residual-block list -> CostFunction::Evaluate -> IRLS weights ->
// Schur complement, libs/vio/src/marginalization.h) against a dense Schur complement assembled
// here from the factors.h residual functions, with every marginalized variable eliminated at once
// by a dense inverse.
#include <map>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "marginalization.h"
#include "semslam/core/check.h"
#include "semslam/vio/feature_depth.h"
#include "semslam/vio/imu_preintegration.h"
#include "semslam/vio/sliding_window.h"
#include "semslam/vio/factors.h"
#include "window_factors.h"

namespace semslam::vio {
namespace {

using internal::FromArray;
using internal::Pose7;
using internal::ResidualBlock;
using internal::ToArray;

constexpr double kSqrtInfo = 500.0;
constexpr double kHuber = 2.0;

struct Obs {
  int pose, point;
  Eigen::Vector2d xy;
  double depth;  // 0 = none
};

// A small window: 4 poses, 6 points; pose 0 (to marginalize) sees points 0-2, pose 3 only point 5.
struct Scene {
  std::vector<Pose7> poses;
  std::vector<Eigen::Vector3d> points;
  std::vector<Obs> obs;
  internal::LinearPrior prior;  // on poses 0 and 1, linearized at their current values
  std::vector<int> prior_poses{0, 1};
};

Scene MakeScene(int seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Scene s;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    s.poses.push_back(ToArray(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * u(rng), axis)),
                                      Eigen::Vector3d(0.3 * i, 0.1 * u(rng), 0.1 * u(rng)))));
  }
  for (int j = 0; j < 6; ++j) s.points.emplace_back(0.5 * j - 1.0 + 0.2 * u(rng), 0.5 * u(rng), 3.0 + u(rng));
  const std::vector<std::vector<int>> seen = {{0, 1, 2}, {0, 1, 2, 3, 4}, {1, 2, 3, 4}, {5}};
  for (int i = 0; i < 4; ++i) {
    for (int j : seen[i]) {
      const Rigid3d pose = FromArray(s.poses[i].data());
      const Eigen::Vector3d pc = PointInCamera(pose, s.points[j]);
      // Observation noise of a few pixels; every third observation is an outlier beyond the Huber
      // threshold, so the IRLS weights matter.
      const double noise = (i + j) % 3 == 0 ? 8.0 : 1.0;
      const Eigen::Vector2d xy = pc.head<2>() / pc.z() + noise / kSqrtInfo * Eigen::Vector2d(u(rng), u(rng));
      const double depth = (i + j) % 2 == 0 ? pc.z() + 0.003 * u(rng) : 0.0;
      s.obs.push_back({i, j, xy, depth});
    }
  }
  std::normal_distribution<double> g;
  s.prior.J = Eigen::MatrixXd(12, 12);
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 12; ++c) s.prior.J(r, c) = g(rng);
  s.prior.r0 = Eigen::VectorXd::LinSpaced(12, -0.5, 0.7);
  for (int i : s.prior_poses) s.prior.lin.push_back(FromArray(s.poses[i].data()));
  return s;
}

double InvSigma(double depth) { return 1.0 / (0.002 * depth); }

std::vector<ResidualBlock> Residuals(Scene* s, ceres::LossFunction* loss) {
  std::vector<ResidualBlock> out;
  for (const Obs& o : s->obs) {
    std::vector<double*> blocks{s->poses[o.pose].data(), s->points[o.point].data()};
    out.push_back({std::make_unique<internal::ReprojectionCost>(o.xy, kSqrtInfo), loss, blocks});
    if (o.depth > 0) out.push_back({std::make_unique<internal::DepthCost>(o.depth, InvSigma(o.depth)), loss, blocks});
  }
  std::vector<double*> prior_blocks;
  for (int i : s->prior_poses) prior_blocks.push_back(s->poses[i].data());
  out.push_back({std::make_unique<internal::PriorCost>(s->prior), nullptr, prior_blocks, true});
  return out;
}

// Dense reference: variables [pose 0..3 (6 each), point 0..5 (3 each)], the factors that touch a
// marginalized variable (and the prior), Huber IRLS weights; then Schur by a dense inverse.
struct Reference {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
};

// The dense Schur complement of the normal equations (H, g) onto the kept columns: H_kk - H_km
// H_mm^-1 H_mk and g_k - H_km H_mm^-1 g_m, the reference every marginalization test holds the prior to.
Reference DenseSchur(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const std::vector<int>& mcols,
                     const std::vector<int>& kcols) {
  auto sub = [&](const std::vector<int>& rows, const std::vector<int>& cols) {
    Eigen::MatrixXd out(rows.size(), cols.size());
    for (size_t a = 0; a < rows.size(); ++a)
      for (size_t b = 0; b < cols.size(); ++b) out(a, b) = H(rows[a], cols[b]);
    return out;
  };
  Eigen::VectorXd gm(mcols.size()), gk(kcols.size());
  for (size_t a = 0; a < mcols.size(); ++a) gm[a] = g[mcols[a]];
  for (size_t a = 0; a < kcols.size(); ++a) gk[a] = g[kcols[a]];
  const Eigen::MatrixXd Hmm_inv = sub(mcols, mcols).inverse();
  const Eigen::MatrixXd Hkm = sub(kcols, mcols);
  return {sub(kcols, kcols) - Hkm * Hmm_inv * Hkm.transpose(), gk - Hkm * Hmm_inv * gm};
}

Reference DenseReference(const Scene& s, const std::vector<int>& marg_poses, const std::vector<int>& marg_points,
                         const std::vector<int>& kept_poses, const std::vector<int>& constant_poses,
                         double huber = kHuber) {
  const int n = 6 * 4 + 3 * 6;
  auto pose_col = [](int i) { return 6 * i; };
  auto point_col = [](int j) { return 24 + 3 * j; };
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  auto contains = [](const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); };
  for (const Obs& o : s.obs) {
    if (!contains(marg_poses, o.pose) && !contains(marg_points, o.point)) continue;
    const Rigid3d pose = FromArray(s.poses[o.pose].data());
    // Each factor as a full-width Jacobian row block.
    std::vector<std::pair<Eigen::MatrixXd, Eigen::VectorXd>> factors;
    Eigen::Vector2d r;
    Matrix26d Jp;
    Matrix23d Jl;
    EXPECT_TRUE(ReprojectionResidual(pose, s.points[o.point], o.xy, kSqrtInfo, &r, &Jp, &Jl));
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2, n);
    J.block<2, 6>(0, pose_col(o.pose)) = Jp;
    J.block<2, 3>(0, point_col(o.point)) = Jl;
    factors.emplace_back(J, r);
    if (o.depth > 0) {
      double rd;
      Matrix16d Jpd;
      Matrix13d Jld;
      DepthResidual(pose, s.points[o.point], o.depth, InvSigma(o.depth), &rd, &Jpd, &Jld);
      Eigen::MatrixXd Jd = Eigen::MatrixXd::Zero(1, n);
      Jd.block<1, 6>(0, pose_col(o.pose)) = Jpd;
      Jd.block<1, 3>(0, point_col(o.point)) = Jld;
      factors.emplace_back(Jd, Eigen::VectorXd::Constant(1, rd));
    }
    for (auto& [Jf, rf] : factors) {
      for (int c : constant_poses) Jf.block(0, pose_col(c), Jf.rows(), 6).setZero();
      const double w = HuberWeight(rf.squaredNorm(), huber);
      H += w * Jf.transpose() * Jf;
      g += w * Jf.transpose() * rf;
    }
  }
  // The prior at its linearization point: r = r0, d r / d dx = J.
  for (size_t a = 0; a < s.prior_poses.size(); ++a) {
    if (contains(constant_poses, s.prior_poses[a])) continue;
    g.segment<6>(pose_col(s.prior_poses[a])) += s.prior.J.middleCols<6>(6 * a).transpose() * s.prior.r0;
    for (size_t b = 0; b < s.prior_poses.size(); ++b) {
      if (contains(constant_poses, s.prior_poses[b])) continue;
      H.block<6, 6>(pose_col(s.prior_poses[a]), pose_col(s.prior_poses[b])) +=
          s.prior.J.middleCols<6>(6 * a).transpose() * s.prior.J.middleCols<6>(6 * b);
    }
  }
  // Select marginalized (m) and kept (k) columns, then H_kk - H_km H_mm^-1 H_mk.
  std::vector<int> mcols, kcols;
  for (int i : marg_poses)
    if (!contains(constant_poses, i))
      for (int c = 0; c < 6; ++c) mcols.push_back(pose_col(i) + c);
  for (int j : marg_points)
    for (int c = 0; c < 3; ++c) mcols.push_back(point_col(j) + c);
  for (int i : kept_poses)
    for (int c = 0; c < 6; ++c) kcols.push_back(pose_col(i) + c);
  return DenseSchur(H, g, mcols, kcols);
}

internal::MarginalizationProblem MakeProblem(Scene* s, const std::vector<int>& marg_points,
                                             const std::vector<int>& kept, int constant_pose) {
  internal::MarginalizationProblem p;
  for (int i = 0; i < 4; ++i) p.blocks[s->poses[i].data()] = {7, 6, i == constant_pose};
  for (auto& point : s->points) p.blocks[point.data()] = {3, 3, false};
  p.dense.push_back(s->poses[0].data());
  for (int j : marg_points) p.points.push_back(s->points[j].data());
  for (int i : kept) p.kept.push_back(s->poses[i].data());
  return p;
}

double RelativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

TEST(Marginalization, GenericPathEqualsDenseSchurComplement) {
  for (int seed : {1, 2, 3}) {
    Scene s = MakeScene(seed);
    ceres::HuberLoss loss(kHuber);
    const std::vector<ResidualBlock> residuals = Residuals(&s, &loss);
    // Pose 3 only sees point 5 (not marginalized): it is kept but not touched.
    const internal::MarginalizationProblem problem = MakeProblem(&s, {0, 1, 2}, {1, 2, 3}, -1);
    const internal::MarginalSystem system = internal::MarginalizeSystem(residuals, problem);
    const Reference ref = DenseReference(s, {0}, {0, 1, 2}, {1, 2, 3}, {});
    ASSERT_EQ(system.H.rows(), 18);
    EXPECT_LT(RelativeError(system.H, ref.H), 1e-9) << "seed " << seed;
    EXPECT_LT(RelativeError(system.g, ref.g), 1e-9) << "seed " << seed;
    EXPECT_EQ(system.touched, (std::vector<char>{1, 1, 0}));

    // The prior on the touched blocks reproduces the reduced Hessian and gradient.
    const internal::MarginalPrior prior = internal::Marginalize(residuals, problem);
    ASSERT_EQ(prior.blocks, (std::vector<double*>{s.poses[1].data(), s.poses[2].data()}));
    const Eigen::MatrixXd Hk = ref.H.topLeftCorner(12, 12);
    const Eigen::VectorXd gk = ref.g.head(12);
    EXPECT_LT(RelativeError(prior.J.transpose() * prior.J, Hk), 1e-8);
    EXPECT_LT(RelativeError(prior.J.transpose() * prior.r0, gk), 1e-8);
  }
}

TEST(Marginalization, ConstantOldestPoseHasNoColumns) {
  Scene s = MakeScene(4);
  ceres::HuberLoss loss(kHuber);
  const std::vector<ResidualBlock> residuals = Residuals(&s, &loss);
  const internal::MarginalizationProblem problem = MakeProblem(&s, {0, 1, 2}, {1, 2, 3}, 0);
  const internal::MarginalSystem system = internal::MarginalizeSystem(residuals, problem);
  const Reference ref = DenseReference(s, {0}, {0, 1, 2}, {1, 2, 3}, {0});
  EXPECT_LT(RelativeError(system.H, ref.H), 1e-9);
  EXPECT_LT(RelativeError(system.g, ref.g), 1e-9);
}

TEST(Marginalization, WithoutLossFactorsAreUnweighted) {
  Scene s = MakeScene(5);
  const std::vector<ResidualBlock> residuals = Residuals(&s, nullptr);
  const internal::MarginalizationProblem problem = MakeProblem(&s, {0, 1, 2}, {1, 2, 3}, -1);
  const internal::MarginalSystem system = internal::MarginalizeSystem(residuals, problem);
  const Reference plain = DenseReference(s, {0}, {0, 1, 2}, {1, 2, 3}, {}, 0.0);  // Huber 0: weight 1
  EXPECT_LT(RelativeError(system.H, plain.H), 1e-9);
  EXPECT_LT(RelativeError(system.g, plain.g), 1e-9);
  // The scene has residuals beyond the Huber threshold, so the robust system differs.
  const Reference robust = DenseReference(s, {0}, {0, 1, 2}, {1, 2, 3}, {});
  EXPECT_GT(RelativeError(system.H, robust.H), 1e-6);
}

// Visual-inertial window: the scene's poses with a speed-bias block each ([v, b_g, b_a]), IMU
// factors 0-1, 1-2, 2-3 (preintegrations of a random IMU stream), and a prior on poses 0, 1 and
// speed-bias 0, 1 (a PriorCost with Euclidean blocks). Marginalizing pose 0 with its speed-bias
// block and points 0-2 must equal a dense Schur complement over [poses | points | speed-bias]
// assembled from ImuResidual (identity extrinsic: IMU pose = camera pose) and factors.h.
struct ImuScene {
  Scene s;
  std::vector<Eigen::Matrix<double, 9, 1>> sb;
  std::vector<ImuPreintegration> pre;
  internal::LinearPrior prior;  // poses 0, 1; speed-bias 0, 1
};

const Eigen::Vector3d kMargGravity(0, 0, -9.81);

ImuScene MakeImuScene(int seed) {
  ImuScene c{MakeScene(seed), {}, {}, {}};
  std::mt19937 rng(100 + seed);
  std::uniform_real_distribution<double> u(-1, 1);
  auto v3 = [&](double scale) { return Eigen::Vector3d(scale * u(rng), scale * u(rng), scale * u(rng)); };
  for (int i = 0; i < 4; ++i) {
    Eigen::Matrix<double, 9, 1> sb;
    sb << v3(0.5), v3(0.01), v3(0.05);
    c.sb.push_back(sb);
  }
  for (int i = 0; i < 3; ++i) {
    ImuBias bias;
    bias.gyro = v3(0.01);
    bias.accel = v3(0.05);
    ImuPreintegration p(ImuPreintegrationOptions(), bias);
    Eigen::Vector3d g0 = v3(0.3), a0 = -kMargGravity + v3(0.5);
    for (int k = 0; k < 40; ++k) {
      const Eigen::Vector3d g1 = g0 + v3(0.05), a1 = a0 + v3(0.1);
      p.Integrate(0.005, g0, a0, g1, a1);
      g0 = g1;
      a0 = a1;
    }
    c.pre.push_back(std::move(p));
  }
  std::normal_distribution<double> g;
  c.prior.J = Eigen::MatrixXd(30, 30);
  for (int r = 0; r < 30; ++r)
    for (int col = 0; col < 30; ++col) c.prior.J(r, col) = g(rng);
  c.prior.r0 = Eigen::VectorXd::LinSpaced(30, -0.5, 0.7);
  for (int i : {0, 1}) c.prior.lin.push_back(FromArray(c.s.poses[i].data()));
  // The speed-bias linearization points differ from the current values: dx != 0 on those blocks.
  for (int i : {0, 1}) c.prior.lin_vectors.emplace_back(c.sb[i] + 0.01 * Eigen::Matrix<double, 9, 1>::Ones());
  return c;
}

std::vector<ResidualBlock> ImuResiduals(ImuScene* c, ceres::LossFunction* loss) {
  std::vector<ResidualBlock> out = Residuals(&c->s, loss);
  out.pop_back();  // the pose-only prior
  for (int i = 0; i < 3; ++i)
    out.push_back({std::make_unique<internal::ImuCost>(c->pre[i], kMargGravity, Rigid3d::Identity()), nullptr,
                   {c->s.poses[i].data(), c->sb[i].data(), c->s.poses[i + 1].data(), c->sb[i + 1].data()}});
  out.push_back({std::make_unique<internal::PriorCost>(c->prior), nullptr,
                 {c->s.poses[0].data(), c->s.poses[1].data(), c->sb[0].data(), c->sb[1].data()}, true});
  return out;
}

ImuState MargImuState(const ImuScene& c, int i) {
  ImuState st;
  st.world_from_imu = FromArray(c.s.poses[i].data());
  st.velocity_world = c.sb[i].head<3>();
  st.bias.gyro = c.sb[i].segment<3>(3);
  st.bias.accel = c.sb[i].tail<3>();
  return st;
}

// Columns: poses 6 x 4 at 0, points 3 x 6 at 24, speed-bias 9 x 4 at 42. Marginalized: pose 0,
// speed-bias 0, points 0-2; kept: poses 1-3, speed-bias 1-3.
Reference DenseImuReference(const ImuScene& c) {
  const Scene& s = c.s;
  const int n = 24 + 18 + 36;
  auto pose_col = [](int i) { return 6 * i; };
  auto point_col = [](int j) { return 24 + 3 * j; };
  auto sb_col = [](int i) { return 42 + 9 * i; };
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  auto accumulate = [&](const Eigen::MatrixXd& J, const Eigen::VectorXd& r, double w) {
    H += w * J.transpose() * J;
    g += w * J.transpose() * r;
  };
  for (const Obs& o : s.obs) {
    if (o.pose != 0 && o.point > 2) continue;
    const Rigid3d pose = FromArray(s.poses[o.pose].data());
    Eigen::Vector2d r;
    Matrix26d Jp;
    Matrix23d Jl;
    EXPECT_TRUE(ReprojectionResidual(pose, s.points[o.point], o.xy, kSqrtInfo, &r, &Jp, &Jl));
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2, n);
    J.block<2, 6>(0, pose_col(o.pose)) = Jp;
    J.block<2, 3>(0, point_col(o.point)) = Jl;
    accumulate(J, r, HuberWeight(r.squaredNorm(), kHuber));
    if (o.depth > 0) {
      double rd;
      Matrix16d Jpd;
      Matrix13d Jld;
      DepthResidual(pose, s.points[o.point], o.depth, InvSigma(o.depth), &rd, &Jpd, &Jld);
      Eigen::MatrixXd Jd = Eigen::MatrixXd::Zero(1, n);
      Jd.block<1, 6>(0, pose_col(o.pose)) = Jpd;
      Jd.block<1, 3>(0, point_col(o.point)) = Jld;
      accumulate(Jd, Eigen::VectorXd::Constant(1, rd), HuberWeight(rd * rd, kHuber));
    }
  }
  // The IMU factor 0-1 (the only one on a marginalized block), whitened.
  ImuResidualJacobians Ji;
  const Vector15d ri = ImuResidual(c.pre[0], MargImuState(c, 0), MargImuState(c, 1), kMargGravity, &Ji);
  const Matrix15d S = c.pre[0].SqrtInformation();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(15, n);
  J.block<15, 6>(0, pose_col(0)) = S * Ji.pose_i;
  J.block<15, 9>(0, sb_col(0)) = S * Ji.speed_bias_i;
  J.block<15, 6>(0, pose_col(1)) = S * Ji.pose_j;
  J.block<15, 9>(0, sb_col(1)) = S * Ji.speed_bias_j;
  accumulate(J, S * ri, 1.0);
  // The prior: poses at their linearization point, speed-bias blocks 0.01 away from theirs.
  Eigen::MatrixXd Jpr = Eigen::MatrixXd::Zero(30, n);
  Jpr.middleCols(pose_col(0), 12) = c.prior.J.leftCols(12);
  Jpr.middleCols(sb_col(0), 18) = c.prior.J.rightCols(18);
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(30);
  dx.tail(18).setConstant(-0.01);
  accumulate(Jpr, c.prior.r0 + c.prior.J * dx, 1.0);
  std::vector<int> mcols, kcols;
  auto range = [](std::vector<int>* v, int from, int count) {
    for (int k = 0; k < count; ++k) v->push_back(from + k);
  };
  range(&mcols, pose_col(0), 6);
  range(&mcols, sb_col(0), 9);
  range(&mcols, point_col(0), 9);
  range(&kcols, pose_col(1), 18);
  range(&kcols, sb_col(1), 27);
  return DenseSchur(H, g, mcols, kcols);
}

TEST(Marginalization, WithImuFactorsEqualsDenseSchurComplement) {
  for (int seed : {1, 2, 3}) {
    ImuScene c = MakeImuScene(seed);
    ceres::HuberLoss loss(kHuber);
    const std::vector<ResidualBlock> residuals = ImuResiduals(&c, &loss);
    internal::MarginalizationProblem problem = MakeProblem(&c.s, {0, 1, 2}, {1, 2, 3}, -1);
    for (auto& sb : c.sb) problem.blocks[sb.data()] = {9, 9, false};
    problem.dense.push_back(c.sb[0].data());
    for (int i : {1, 2, 3}) problem.kept.push_back(c.sb[i].data());
    const internal::MarginalSystem system = internal::MarginalizeSystem(residuals, problem);
    const Reference ref = DenseImuReference(c);
    ASSERT_EQ(system.H.rows(), 18 + 27);
    EXPECT_LT(RelativeError(system.H, ref.H), 1e-9) << "seed " << seed;
    EXPECT_LT(RelativeError(system.g, ref.g), 1e-9) << "seed " << seed;
    // Pose 3 sees only point 5; speed-bias 2 and 3 are linked by IMU factors that stay.
    EXPECT_EQ(system.touched, (std::vector<char>{1, 1, 0, 1, 0, 0}));
    // The IMU information reached the kept speed-bias block 1 (and couples it with pose 1).
    EXPECT_GT((ref.H.block<9, 9>(18, 18).norm()), 1.0);
    EXPECT_GT((ref.H.block<6, 9>(0, 18).norm()), 1e-3);

    const internal::MarginalPrior prior = internal::Marginalize(residuals, problem);
    ASSERT_EQ(prior.blocks, (std::vector<double*>{c.s.poses[1].data(), c.s.poses[2].data(), c.sb[1].data()}));
    std::vector<int> rows;
    for (int k = 0; k < 12; ++k) rows.push_back(k);
    for (int k = 18; k < 27; ++k) rows.push_back(k);
    Eigen::MatrixXd Hk(21, 21);
    Eigen::VectorXd gk(21);
    for (int a = 0; a < 21; ++a) {
      gk[a] = ref.g[rows[a]];
      for (int b = 0; b < 21; ++b) Hk(a, b) = ref.H(rows[a], rows[b]);
    }
    EXPECT_LT(RelativeError(prior.J.transpose() * prior.J, Hk), 1e-8);
    EXPECT_LT(RelativeError(prior.J.transpose() * prior.r0, gk), 1e-8);
  }
}

// A prior with Euclidean blocks: r = r0 + J dx, with dx = x - lin on those blocks and the
// Jacobian of a Euclidean block its J columns (checked against central differences).
TEST(Marginalization, PriorCostWithSpeedBiasBlocks) {
  ImuScene c = MakeImuScene(7);
  internal::PriorCost cost(c.prior);
  ASSERT_EQ(cost.parameter_block_sizes(), (std::vector<int32_t>{7, 7, 9, 9}));
  std::vector<const double*> params{c.s.poses[0].data(), c.s.poses[1].data(), c.sb[0].data(), c.sb[1].data()};
  Eigen::VectorXd r(30);
  std::vector<std::vector<double>> jac{std::vector<double>(30 * 7), std::vector<double>(30 * 7),
                                       std::vector<double>(30 * 9), std::vector<double>(30 * 9)};
  std::vector<double*> jp{jac[0].data(), jac[1].data(), jac[2].data(), jac[3].data()};
  ASSERT_TRUE(cost.Evaluate(params.data(), r.data(), jp.data()));
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(30);
  dx.tail(18).setConstant(-0.01);
  EXPECT_LT((r - (c.prior.r0 + c.prior.J * dx)).norm(), 1e-12);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::MatrixXd J3 = Eigen::Map<const RowMajor>(jac[3].data(), 30, 9);
  EXPECT_LT((J3 - c.prior.J.rightCols(9)).norm(), 1e-12);
  Eigen::Matrix<double, 9, 1> x = c.sb[1];
  const double h = 1e-6;
  for (int k = 0; k < 9; ++k) {
    Eigen::Matrix<double, 9, 1> xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    Eigen::VectorXd rp(30), rm(30);
    params[3] = xp.data();
    cost.Evaluate(params.data(), rp.data(), nullptr);
    params[3] = xm.data();
    cost.Evaluate(params.data(), rm.data(), nullptr);
    EXPECT_LT(((rp - rm) / (2 * h) - J3.col(k)).norm(), 1e-6) << k;
  }
}

// Programmer errors are SEMSLAM_CHECKs (CheckError), not silent fallbacks.
TEST(Marginalization, ProgrammerErrorsAreChecks) {
  Scene s = MakeScene(6);
  // A factor on two marginalized points is not arrow-shaped.
  std::vector<ResidualBlock> residuals;
  residuals.push_back({std::make_unique<internal::ReprojectionCost>(Eigen::Vector2d::Zero(), 1.0), nullptr,
                       {s.points[0].data(), s.points[1].data()}});
  internal::MarginalizationProblem problem = MakeProblem(&s, {0, 1}, {1, 2, 3}, -1);
  EXPECT_THROW(internal::MarginalizeSystem(residuals, problem), CheckError);
  // A factor on a block the problem does not know.
  Eigen::Vector3d stray(0, 0, 3);
  residuals.clear();
  residuals.push_back({std::make_unique<internal::ReprojectionCost>(Eigen::Vector2d::Zero(), 1.0), nullptr,
                       {s.poses[0].data(), stray.data()}});
  EXPECT_THROW(internal::MarginalizeSystem(residuals, MakeProblem(&s, {}, {1, 2, 3}, -1)), CheckError);

  EXPECT_THROW(SchurMarginalize(Eigen::MatrixXd::Identity(6, 6), Eigen::VectorXd::Zero(6), 7, nullptr, nullptr),
               CheckError);
  Eigen::MatrixXd J;
  Eigen::VectorXd r0;
  EXPECT_THROW(PriorFromHessian(Eigen::MatrixXd::Identity(6, 6), Eigen::VectorXd::Zero(5), &J, &r0), CheckError);

  FeatureDepthOptions depth_options;
  depth_options.window_radius_px = 6;  // beyond what Check() accepts
  EXPECT_THROW(SampleFeatureDepth(DepthImage(10, 10, 1, 1.0f), Eigen::Vector2d(5, 5), depth_options), CheckError);

  SlidingWindow window(SlidingWindowOptions(), 500.0);
  EXPECT_THROW(window.AddLandmark(1, Eigen::Vector3d(0, 0, 2), Observation()), CheckError);
  window.AddKeyframe(5, Rigid3d::Identity(), {});
  EXPECT_THROW(window.AddKeyframe(5, Rigid3d::Identity(), {}), CheckError);
}

}  // namespace
}  // namespace semslam::vio
