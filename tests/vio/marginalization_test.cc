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
