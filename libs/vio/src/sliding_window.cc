#include "semslam/vio/sliding_window.h"

#include <algorithm>
#include <array>
#include <set>
#include <unordered_map>

#include <ceres/ceres.h>

#include "semslam/core/so3.h"
#include "semslam/vio/factors.h"

namespace semslam::vio {

Status SlidingWindowOptions::Check() const {
  if (window_size < 2) return InvalidArgument("window.window_size must be >= 2");
  if (!(reprojection_sigma_px > 0)) return InvalidArgument("window.reprojection_sigma_px must be > 0");
  if (huber_sigmas < 0) return InvalidArgument("window.huber_sigmas must be >= 0");
  if (max_iterations < 1) return InvalidArgument("window.max_iterations must be >= 1");
  if (!(outlier_threshold_px > 0)) return InvalidArgument("window.outlier_threshold_px must be > 0");
  return depth_noise.Check();
}

namespace {

using Pose7 = std::array<double, 7>;  // tx ty tz qx qy qz qw

Pose7 ToArray(const Rigid3d& p) {
  const Eigen::Quaterniond q = p.rotation.normalized();
  return {p.translation.x(), p.translation.y(), p.translation.z(), q.x(), q.y(), q.z(), q.w()};
}

Rigid3d FromArray(const double* a) {
  return Rigid3d(Eigen::Quaterniond(a[6], a[3], a[4], a[5]), Eigen::Vector3d(a[0], a[1], a[2]));
}

// t + dt, q * Exp(dphi). Cost functions return ambient Jacobians whose first six columns are the
// tangent Jacobian (and the last column zero), so PlusJacobian is [I6; 0].
class PoseManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    Vector6d d;
    for (int i = 0; i < 6; ++i) d[i] = delta[i];
    const Pose7 out = ToArray(BoxPlus(FromArray(x), d));
    std::copy(out.begin(), out.end(), x_plus_delta);
    return true;
  }
  bool PlusJacobian(const double* /*x*/, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J.topRows<6>().setIdentity();
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    const Vector6d d = BoxMinus(FromArray(y), FromArray(x));
    for (int i = 0; i < 6; ++i) y_minus_x[i] = d[i];
    return true;
  }
  bool MinusJacobian(const double* /*x*/, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J.leftCols<6>().setIdentity();
    return true;
  }
};

class ReprojectionCost : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  ReprojectionCost(const Eigen::Vector2d& xy, double sqrt_info) : xy_(xy), sqrt_info_(sqrt_info) {}
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const Rigid3d pose = FromArray(params[0]);
    const Eigen::Vector3d p(params[1][0], params[1][1], params[1][2]);
    Eigen::Vector2d r;
    Matrix26d Jp;
    Matrix23d Jl;
    const bool want = jacobians != nullptr;
    if (!ReprojectionResidual(pose, p, xy_, sqrt_info_, &r, want ? &Jp : nullptr, want ? &Jl : nullptr)) {
      r.setZero();
      Jp.setZero();
      Jl.setZero();
    }
    residuals[0] = r[0];
    residuals[1] = r[1];
    if (want) {
      if (jacobians[0] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[0]);
        J.leftCols<6>() = Jp;
        J.col(6).setZero();
      }
      if (jacobians[1] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J1(jacobians[1]);
        J1 = Jl;
      }
    }
    return true;
  }

 private:
  Eigen::Vector2d xy_;
  double sqrt_info_;
};

// Two rows, the second always zero, so that every residual block of a landmark has 2 rows: Ceres'
// Schur eliminator then runs its fixed-size <2, 3, 6> specialization instead of the dynamic-size
// one (mixed 1- and 2-row blocks). The cost (and the Huber loss of the block) is unchanged.
class DepthCost : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  DepthCost(double depth, double inv_sigma) : depth_(depth), inv_sigma_(inv_sigma) {}
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const Rigid3d pose = FromArray(params[0]);
    const Eigen::Vector3d p(params[1][0], params[1][1], params[1][2]);
    Matrix16d Jp;
    Matrix13d Jl;
    const bool want = jacobians != nullptr;
    DepthResidual(pose, p, depth_, inv_sigma_, residuals, want ? &Jp : nullptr, want ? &Jl : nullptr);
    residuals[1] = 0;
    if (want) {
      if (jacobians[0] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[0]);
        J.setZero();
        J.block<1, 6>(0, 0) = Jp;
      }
      if (jacobians[1] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J1(jacobians[1]);
        J1.setZero();
        J1.row(0) = Jl;
      }
    }
    return true;
  }

 private:
  double depth_, inv_sigma_;
};

}  // namespace

// Linear prior 1/2 |r0 + J dx|^2 on keyframe poses, dx_i = BoxMinus(x_i, lin_i).
struct SlidingWindow::Prior {
  std::vector<uint64_t> ids;
  std::vector<Rigid3d> lin;
  Eigen::MatrixXd J;
  Eigen::VectorXd r0;

  // Residual and per-pose Jacobians (m x 6) at the given poses.
  void Linearize(const std::vector<Rigid3d>& poses, Eigen::VectorXd* r, std::vector<Eigen::MatrixXd>* jac) const {
    Eigen::VectorXd dx(6 * ids.size());
    if (jac != nullptr) jac->resize(ids.size());
    for (size_t i = 0; i < ids.size(); ++i) {
      const Vector6d d = BoxMinus(poses[i], lin[i]);
      dx.segment<6>(6 * i) = d;
      if (jac != nullptr) {
        Eigen::MatrixXd Ji = J.middleCols(6 * i, 6);
        Ji.rightCols(3) = Ji.rightCols(3) * RightJacobianInverseSO3(d.tail<3>());
        (*jac)[i] = Ji;
      }
    }
    *r = r0 + J * dx;
  }
};

namespace {

class PriorCost : public ceres::CostFunction {
 public:
  explicit PriorCost(const SlidingWindow::Prior& prior) : prior_(prior) {
    for (size_t i = 0; i < prior.ids.size(); ++i) mutable_parameter_block_sizes()->push_back(7);
    set_num_residuals(static_cast<int>(prior.r0.size()));
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    std::vector<Rigid3d> poses(prior_.ids.size());
    for (size_t i = 0; i < poses.size(); ++i) poses[i] = FromArray(params[i]);
    Eigen::VectorXd r;
    std::vector<Eigen::MatrixXd> jac;
    prior_.Linearize(poses, &r, jacobians != nullptr ? &jac : nullptr);
    const int m = static_cast<int>(r.size());
    Eigen::Map<Eigen::VectorXd>(residuals, m) = r;
    if (jacobians != nullptr) {
      for (size_t i = 0; i < poses.size(); ++i) {
        if (jacobians[i] == nullptr) continue;
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>> J(jacobians[i], m, 7);
        J.leftCols<6>() = jac[i];
        J.col(6).setZero();
      }
    }
    return true;
  }

 private:
  SlidingWindow::Prior prior_;  // a copy: the window replaces its prior only between solves
};

}  // namespace

SlidingWindow::SlidingWindow(const SlidingWindowOptions& options, double focal_px)
    : options_(options), focal_px_(focal_px) {}

SlidingWindow::~SlidingWindow() = default;

bool SlidingWindow::has_prior() const { return prior_ != nullptr; }

void SlidingWindow::Reset() {
  for (const auto& [id, pose] : poses_) retired_.emplace_back(id, pose);
  poses_.clear();
  landmarks_.clear();
  prior_.reset();
  gauge_fixed_ = false;
}

const Landmark* SlidingWindow::FindLandmark(uint64_t id) const {
  const auto it = landmarks_.find(id);
  return it == landmarks_.end() ? nullptr : &it->second;
}

void SlidingWindow::ForgetLandmarks(const std::vector<uint64_t>& ids) {
  for (uint64_t id : ids) {
    auto it = landmarks_.find(id);
    if (it == landmarks_.end()) continue;
    it->second.tracked = false;
    if (it->second.observations.empty()) landmarks_.erase(it);
  }
}

void SlidingWindow::AddKeyframe(uint64_t keyframe_id, const Rigid3d& world_from_cam,
                                const std::vector<std::pair<uint64_t, Observation>>& observations) {
  if (poses_.empty() && prior_ == nullptr) {
    gauge_keyframe_ = keyframe_id;
    gauge_fixed_ = true;
  }
  poses_[keyframe_id] = world_from_cam;
  for (const auto& [lid, obs] : observations) {
    auto it = landmarks_.find(lid);
    if (it == landmarks_.end()) continue;
    Observation o = obs;
    o.keyframe_id = keyframe_id;
    it->second.observations.push_back(o);
  }
}

void SlidingWindow::AddLandmark(uint64_t landmark_id, const Eigen::Vector3d& p_world, const Observation& observation) {
  Landmark& l = landmarks_[landmark_id];
  l.p_world = p_world;
  l.tracked = true;
  l.observations.clear();
  Observation o = observation;
  o.keyframe_id = poses_.empty() ? 0 : poses_.rbegin()->first;
  l.observations.push_back(o);
}

namespace {

bool Eligible(const Landmark& l, bool use_depth) {
  if (l.observations.empty()) return false;
  if (use_depth) {
    for (const Observation& o : l.observations)
      if (o.depth_m > 0) return true;
    return false;
  }
  return l.observations.size() >= 3;
}

}  // namespace

WindowStats SlidingWindow::Optimize() {
  WindowStats stats;
  stats.keyframes = static_cast<int>(poses_.size());
  if (poses_.empty()) return stats;
  const double sqrt_info = focal_px_ / options_.reprojection_sigma_px;

  std::map<uint64_t, Pose7> pose_blocks;
  for (const auto& [id, pose] : poses_) pose_blocks[id] = ToArray(pose);
  std::map<uint64_t, Eigen::Vector3d> point_blocks;

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  PoseManifold manifold;
  for (auto& [id, block] : pose_blocks) {
    problem.AddParameterBlock(block.data(), 7, &manifold);
    if (gauge_fixed_ && id == gauge_keyframe_) problem.SetParameterBlockConstant(block.data());
  }
  std::unique_ptr<ceres::LossFunction> loss;
  if (options_.huber_sigmas > 0) loss = std::make_unique<ceres::HuberLoss>(options_.huber_sigmas);
  ceres::LossFunction* used_loss = loss.get();

  for (auto& [lid, l] : landmarks_) {
    if (!Eligible(l, options_.use_depth_residuals)) continue;
    Eigen::Vector3d& p = point_blocks[lid];
    p = l.p_world;
    for (const Observation& o : l.observations) {
      auto pit = pose_blocks.find(o.keyframe_id);
      if (pit == pose_blocks.end()) continue;
      problem.AddResidualBlock(new ReprojectionCost(o.xy, sqrt_info), used_loss, pit->second.data(), p.data());
      ++stats.residuals;
      if (options_.use_depth_residuals && o.depth_m > 0) {
        problem.AddResidualBlock(new DepthCost(o.depth_m, 1.0 / options_.depth_noise.Sigma(o.depth_m)), used_loss,
                                 pit->second.data(), p.data());
        ++stats.residuals;
      }
    }
  }
  stats.landmarks = static_cast<int>(point_blocks.size());
  if (prior_ != nullptr) {
    std::vector<double*> blocks;
    bool complete = true;
    for (uint64_t id : prior_->ids) {
      auto it = pose_blocks.find(id);
      if (it == pose_blocks.end()) {
        complete = false;
        break;
      }
      blocks.push_back(it->second.data());
    }
    if (complete && !blocks.empty()) problem.AddResidualBlock(new PriorCost(*prior_), nullptr, blocks);
  }

  if (stats.residuals > 0) {
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_SCHUR;
    // No explicit ParameterBlockOrdering: its groups are sets ordered by pointer value, which
    // makes the pose order (and the rounding) depend on heap addresses, i.e. not deterministic.
    so.max_num_iterations = options_.max_iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    stats.ceres_iterations = static_cast<int>(summary.iterations.size());
    stats.initial_cost = summary.initial_cost;
    stats.final_cost = summary.final_cost;
    if (summary.IsSolutionUsable()) {
      for (const auto& [id, block] : pose_blocks) poses_[id] = FromArray(block.data());
      for (const auto& [lid, p] : point_blocks) landmarks_[lid].p_world = p;
    }
  }

  // Outlier observations (and landmarks left without any) leave the window.
  const double thr = options_.outlier_threshold_px / focal_px_;
  for (auto it = landmarks_.begin(); it != landmarks_.end();) {
    Landmark& l = it->second;
    if (point_blocks.count(it->first) == 0) {
      ++it;
      continue;
    }
    auto& obs = l.observations;
    const size_t before = obs.size();
    obs.erase(std::remove_if(obs.begin(), obs.end(),
                             [&](const Observation& o) {
                               const auto pit = poses_.find(o.keyframe_id);
                               if (pit == poses_.end()) return false;
                               Eigen::Vector2d r;
                               if (!ReprojectionResidual(pit->second, l.p_world, o.xy, 1.0, &r)) return true;
                               if (r.norm() > thr) return true;
                               if (o.depth_m > 0) {
                                 const double z = PointInCamera(pit->second, l.p_world).z();
                                 if (std::abs(z - o.depth_m) > 5.0 * options_.depth_noise.Sigma(o.depth_m)) return true;
                               }
                               return false;
                             }),
              obs.end());
    stats.removed_outliers += static_cast<int>(before - obs.size());
    if (obs.empty()) {
      it = landmarks_.erase(it);
    } else {
      ++it;
    }
  }

  if (static_cast<int>(poses_.size()) > options_.window_size) {
    if (options_.marginalize) {
      MarginalizeOldest();
    } else {
      DropOldest();
    }
    stats.marginalized = true;
  }
  return stats;
}

void SlidingWindow::RemoveObservationsOf(uint64_t keyframe_id) {
  for (auto it = landmarks_.begin(); it != landmarks_.end();) {
    auto& obs = it->second.observations;
    obs.erase(std::remove_if(obs.begin(), obs.end(), [&](const Observation& o) { return o.keyframe_id == keyframe_id; }),
              obs.end());
    if (obs.empty() && !it->second.tracked) {
      it = landmarks_.erase(it);
    } else {
      ++it;
    }
  }
}

void SlidingWindow::DropOldest() {
  const auto oldest = poses_.begin();
  const uint64_t id = oldest->first;
  retired_.emplace_back(id, oldest->second);
  poses_.erase(oldest);
  RemoveObservationsOf(id);
  if (gauge_fixed_ && id == gauge_keyframe_) {
    // Hold the gauge with the next keyframe.
    gauge_keyframe_ = poses_.begin()->first;
  }
}

void SlidingWindow::MarginalizeOldest() {
  const uint64_t oldest = poses_.begin()->first;
  const bool oldest_variable = !(gauge_fixed_ && oldest == gauge_keyframe_);
  const double sqrt_info = focal_px_ / options_.reprojection_sigma_px;

  // Pose variables: the oldest first (when it is a variable), then the others.
  std::vector<uint64_t> order;
  if (oldest_variable) order.push_back(oldest);
  for (const auto& [id, pose] : poses_)
    if (id != oldest) order.push_back(id);
  std::unordered_map<uint64_t, int> index;
  for (size_t i = 0; i < order.size(); ++i) index[order[i]] = static_cast<int>(i);
  const int n = 6 * static_cast<int>(order.size());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  std::vector<char> touched(order.size(), 0);

  // Landmarks observed by the oldest keyframe are marginalized with all their factors; their
  // 3x3 blocks are eliminated one by one (Schur on the arrow-shaped system).
  for (const auto& [lid, l] : landmarks_) {
    if (!Eligible(l, options_.use_depth_residuals)) continue;
    const bool seen = std::any_of(l.observations.begin(), l.observations.end(),
                                  [&](const Observation& o) { return o.keyframe_id == oldest; });
    if (!seen) continue;
    Eigen::Matrix3d Hll = Eigen::Matrix3d::Zero();
    Eigen::Vector3d gl = Eigen::Vector3d::Zero();
    std::map<int, Eigen::Matrix<double, 6, 3>> Hpl;  // pose index -> block
    // Generic over the fixed-size Jacobians (no dynamic-size temporaries, no heap allocation).
    auto add = [&](int pi, const auto& Jp, const auto& Jl, const auto& r) {
      const double w = HuberWeight(r.squaredNorm(), options_.huber_sigmas);
      Hll += w * Jl.transpose() * Jl;
      gl += w * Jl.transpose() * r;
      if (pi < 0) return;
      H.block<6, 6>(6 * pi, 6 * pi) += w * Jp.transpose() * Jp;
      g.segment<6>(6 * pi) += w * Jp.transpose() * r;
      Hpl[pi] += w * Jp.transpose() * Jl;
      touched[pi] = 1;
    };
    for (const Observation& o : l.observations) {
      const auto pit = poses_.find(o.keyframe_id);
      if (pit == poses_.end()) continue;
      const auto iit = index.find(o.keyframe_id);
      const int pi = iit == index.end() ? -1 : iit->second;
      Eigen::Vector2d r;
      Matrix26d Jp;
      Matrix23d Jl;
      if (ReprojectionResidual(pit->second, l.p_world, o.xy, sqrt_info, &r, &Jp, &Jl)) {
        if (pi >= 0 && Hpl.count(pi) == 0) Hpl[pi].setZero();
        add(pi, Jp, Jl, r);
      }
      if (options_.use_depth_residuals && o.depth_m > 0) {
        double rd;
        Matrix16d Jpd;
        Matrix13d Jld;
        DepthResidual(pit->second, l.p_world, o.depth_m, 1.0 / options_.depth_noise.Sigma(o.depth_m), &rd, &Jpd, &Jld);
        if (pi >= 0 && Hpl.count(pi) == 0) Hpl[pi].setZero();
        add(pi, Jpd, Jld, Eigen::Matrix<double, 1, 1>(rd));
      }
    }
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(Hll);
    if (ldlt.info() != Eigen::Success || !(Hll.determinant() > 1e-12)) continue;  // should not happen: eligible
    const Eigen::Matrix3d Hll_inv = Hll.inverse();
    for (const auto& [pa, Ba] : Hpl) {
      g.segment<6>(6 * pa) -= Ba * Hll_inv * gl;
      for (const auto& [pb, Bb] : Hpl) H.block<6, 6>(6 * pa, 6 * pb) -= Ba * Hll_inv * Bb.transpose();
    }
  }

  // The previous prior.
  if (prior_ != nullptr) {
    std::vector<Rigid3d> poses;
    bool complete = true;
    for (uint64_t id : prior_->ids) {
      if (poses_.count(id) == 0) {
        complete = false;
        break;
      }
      poses.push_back(poses_.at(id));
    }
    if (complete) {
      Eigen::VectorXd r;
      std::vector<Eigen::MatrixXd> jac;
      prior_->Linearize(poses, &r, &jac);
      for (size_t a = 0; a < prior_->ids.size(); ++a) {
        const auto ia = index.find(prior_->ids[a]);
        if (ia == index.end()) continue;  // constant pose
        touched[ia->second] = 1;
        g.segment<6>(6 * ia->second) += jac[a].transpose() * r;
        for (size_t b = 0; b < prior_->ids.size(); ++b) {
          const auto ib = index.find(prior_->ids[b]);
          if (ib == index.end()) continue;
          H.block<6, 6>(6 * ia->second, 6 * ib->second) += jac[a].transpose() * jac[b];
        }
      }
    }
  }

  // Eliminate the oldest pose, then keep the touched remaining poses.
  Eigen::MatrixXd Hr;
  Eigen::VectorXd gr;
  std::vector<uint64_t> kept_ids;
  std::vector<int> kept_index;
  const int first = oldest_variable ? 1 : 0;
  if (oldest_variable) {
    SchurMarginalize(H, g, 6, &Hr, &gr);
  } else {
    Hr = H;
    gr = g;
  }
  for (size_t i = first; i < order.size(); ++i) {
    if (!touched[i]) continue;
    kept_ids.push_back(order[i]);
    kept_index.push_back(static_cast<int>(i) - first);
  }
  auto new_prior = std::make_unique<Prior>();
  if (!kept_ids.empty()) {
    const int m = 6 * static_cast<int>(kept_ids.size());
    Eigen::MatrixXd Hk(m, m);
    Eigen::VectorXd gk(m);
    for (size_t a = 0; a < kept_ids.size(); ++a) {
      gk.segment<6>(6 * a) = gr.segment<6>(6 * kept_index[a]);
      for (size_t b = 0; b < kept_ids.size(); ++b)
        Hk.block<6, 6>(6 * a, 6 * b) = Hr.block<6, 6>(6 * kept_index[a], 6 * kept_index[b]);
    }
    new_prior->ids = kept_ids;
    for (uint64_t id : kept_ids) new_prior->lin.push_back(poses_.at(id));
    PriorFromHessian(Hk, gk, &new_prior->J, &new_prior->r0);
  }
  retired_.emplace_back(oldest, poses_.at(oldest));
  poses_.erase(oldest);
  RemoveObservationsOf(oldest);
  gauge_fixed_ = false;
  prior_ = new_prior->ids.empty() ? nullptr : std::move(new_prior);
  if (prior_ == nullptr && !poses_.empty()) {
    // Nothing linked the marginalized keyframe to the rest: hold the gauge with the next one.
    gauge_keyframe_ = poses_.begin()->first;
    gauge_fixed_ = true;
  }
}

}  // namespace semslam::vio
