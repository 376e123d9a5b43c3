#include "semslam/vio/sliding_window.h"

#include <algorithm>
#include <unordered_map>

#include <ceres/ceres.h>

#include "marginalization.h"
#include "semslam/core/check.h"
#include "semslam/vio/factors.h"
#include "window_factors.h"

namespace semslam::vio {

Status SlidingWindowOptions::Check() const {
  if (window_size < 2) return InvalidArgument("window.window_size must be >= 2");
  if (!(reprojection_sigma_px > 0)) return InvalidArgument("window.reprojection_sigma_px must be > 0");
  if (huber_sigmas < 0) return InvalidArgument("window.huber_sigmas must be >= 0");
  if (max_iterations < 1) return InvalidArgument("window.max_iterations must be >= 1");
  if (!(outlier_threshold_px > 0)) return InvalidArgument("window.outlier_threshold_px must be > 0");
  return depth_noise.Check();
}

using internal::FromArray;
using internal::Pose7;
using internal::ResidualBlock;
using internal::ToArray;

// Linear prior left by marginalization on the keyframes `ids` (in the prior's block order).
struct SlidingWindow::Prior {
  std::vector<uint64_t> ids;
  std::vector<uint64_t> speed_bias_ids;  // Euclidean blocks after the poses (linear.lin_vectors)
  internal::LinearPrior linear;
};

// The window as a factor graph: parameter blocks (Ceres layout) and the residual blocks on them.
struct SlidingWindow::Graph {
  std::map<uint64_t, Pose7> poses;
  std::map<uint64_t, Eigen::Vector3d> points;  // landmarks with factors
  std::map<uint64_t, Eigen::Matrix<double, 9, 1>> speed_bias;  // keyframes with an IMU state
  std::unique_ptr<ceres::LossFunction> loss;   // robust loss of the measurement factors (null: none)
  std::vector<ResidualBlock> residuals;
};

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
  speed_bias_.clear();
  imu_factors_.clear();
}

void SlidingWindow::EnableImu(const Eigen::Vector3d& gravity_world, const Rigid3d& imu_from_cam) {
  imu_enabled_ = true;
  gravity_ = gravity_world;
  imu_from_cam_ = imu_from_cam;
}

void SlidingWindow::DisableImu() {
  imu_enabled_ = false;
  speed_bias_.clear();
  imu_factors_.clear();
  if (prior_ != nullptr && !prior_->speed_bias_ids.empty()) {
    prior_.reset();
    if (!poses_.empty()) {
      // Without the prior nothing holds the gauge: the oldest keyframe does.
      gauge_keyframe_ = poses_.begin()->first;
      gauge_fixed_ = true;
    }
  }
}

void SlidingWindow::SetSpeedBias(uint64_t keyframe_id, const Eigen::Vector3d& velocity_world, const ImuBias& bias) {
  SEMSLAM_CHECK_MSG(imu_enabled_, "SetSpeedBias before EnableImu");
  SEMSLAM_CHECK_MSG(poses_.count(keyframe_id) > 0, "SetSpeedBias on a keyframe outside the window");
  Eigen::Matrix<double, 9, 1> sb;
  sb << velocity_world, bias.gyro, bias.accel;
  speed_bias_[keyframe_id] = sb;
}

void SlidingWindow::AddImuFactor(uint64_t from_id, uint64_t to_id, ImuPreintegration preintegration) {
  SEMSLAM_CHECK_MSG(imu_enabled_, "AddImuFactor before EnableImu");
  SEMSLAM_CHECK_MSG(from_id < to_id && poses_.count(from_id) > 0 && poses_.count(to_id) > 0,
                    "AddImuFactor needs two window keyframes in order");
  imu_factors_.insert_or_assign(from_id, ImuFactor{to_id, std::move(preintegration)});
}

std::optional<ImuState> SlidingWindow::KeyframeImuState(uint64_t keyframe_id) const {
  const auto sb = speed_bias_.find(keyframe_id);
  const auto pose = poses_.find(keyframe_id);
  if (sb == speed_bias_.end() || pose == poses_.end()) return std::nullopt;
  ImuState s;
  s.world_from_imu = pose->second * imu_from_cam_.Inverse();
  s.velocity_world = sb->second.head<3>();
  s.bias.gyro = sb->second.segment<3>(3);
  s.bias.accel = sb->second.tail<3>();
  return s;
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
  SEMSLAM_CHECK_MSG(poses_.empty() || keyframe_id > poses_.rbegin()->first, "keyframe ids must increase");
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
  SEMSLAM_CHECK_MSG(!poses_.empty(), "AddLandmark before the first AddKeyframe");
  Landmark& l = landmarks_[landmark_id];
  l.p_world = p_world;
  l.tracked = true;
  l.observations.clear();
  Observation o = observation;
  o.keyframe_id = poses_.rbegin()->first;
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
  for (auto& [from, factor] : imu_factors_) {
    const auto sb = speed_bias_.find(from);
    if (sb == speed_bias_.end()) continue;
    ImuBias bias;
    bias.gyro = sb->second.segment<3>(3);
    bias.accel = sb->second.tail<3>();
    factor.preintegration.UpdateBias(bias);
  }
  Graph graph;
  AddParameterBlocks(&graph);
  stats.residuals = AddFactors(&graph);
  stats.landmarks = static_cast<int>(graph.points.size());
  if (stats.residuals > 0) Solve(&graph, &stats);
  RemoveOutliers(graph, &stats);
  if (static_cast<int>(poses_.size()) > options_.window_size) {
    if (options_.marginalize) {
      MarginalizeOldest(&graph);
    } else {
      DropOldest();
    }
    stats.marginalized = true;
  }
  return stats;
}

void SlidingWindow::AddParameterBlocks(Graph* graph) const {
  for (const auto& [id, pose] : poses_) graph->poses[id] = ToArray(pose);
  for (const auto& [lid, l] : landmarks_)
    if (Eligible(l, options_.use_depth_residuals)) graph->points[lid] = l.p_world;
  for (const auto& [id, sb] : speed_bias_)
    if (poses_.count(id) > 0) graph->speed_bias[id] = sb;
  if (options_.huber_sigmas > 0) graph->loss = std::make_unique<ceres::HuberLoss>(options_.huber_sigmas);
}

int SlidingWindow::AddFactors(Graph* graph) const {
  graph->residuals.clear();
  const double sqrt_info = focal_px_ / options_.reprojection_sigma_px;
  ceres::LossFunction* loss = graph->loss.get();
  auto add = [&](ceres::CostFunction* cost, ceres::LossFunction* robust, std::vector<double*> blocks) {
    graph->residuals.push_back({std::unique_ptr<ceres::CostFunction>(cost), robust, std::move(blocks)});
  };
  int measurements = 0;
  for (const auto& [lid, l] : landmarks_) {
    if (!Eligible(l, options_.use_depth_residuals)) continue;
    const auto point = graph->points.find(lid);
    SEMSLAM_CHECK_MSG(point != graph->points.end(), "eligible landmark without a parameter block");
    for (const Observation& o : l.observations) {
      const auto pose = graph->poses.find(o.keyframe_id);
      if (pose == graph->poses.end()) continue;
      add(new internal::ReprojectionCost(o.xy, sqrt_info), loss, {pose->second.data(), point->second.data()});
      ++measurements;
      if (options_.use_depth_residuals && o.depth_m > 0) {
        add(new internal::DepthCost(o.depth_m, 1.0 / options_.depth_noise.Sigma(o.depth_m)), loss,
            {pose->second.data(), point->second.data()});
        ++measurements;
      }
    }
  }
  for (const auto& [from, factor] : imu_factors_) {
    const auto pi = graph->poses.find(from), pj = graph->poses.find(factor.to);
    const auto si = graph->speed_bias.find(from), sj = graph->speed_bias.find(factor.to);
    if (pi == graph->poses.end() || pj == graph->poses.end() || si == graph->speed_bias.end() ||
        sj == graph->speed_bias.end())
      continue;
    add(new internal::ImuCost(factor.preintegration, gravity_, imu_from_cam_), nullptr,
        {pi->second.data(), si->second.data(), pj->second.data(), sj->second.data()});
    ++measurements;
  }
  if (prior_ != nullptr) {
    std::vector<double*> blocks;
    for (uint64_t id : prior_->ids) {
      const auto it = graph->poses.find(id);
      if (it == graph->poses.end()) return measurements;  // incomplete prior: not used
      blocks.push_back(it->second.data());
    }
    for (uint64_t id : prior_->speed_bias_ids) {
      const auto it = graph->speed_bias.find(id);
      if (it == graph->speed_bias.end()) return measurements;
      blocks.push_back(it->second.data());
    }
    if (!blocks.empty()) {
      add(new internal::PriorCost(prior_->linear), nullptr, std::move(blocks));
      graph->residuals.back().is_prior = true;
    }
  }
  return measurements;
}

namespace {

// Visual-inertial solves: a copy of the window's blocks in one array (poses, speed-bias, points in
// id order), so that an explicit elimination ordering (landmarks first) is deterministic: Ceres
// orders a group's blocks by address, which here is the array order. Without it Ceres' own
// independent-set ordering also eliminates speed-bias blocks (no landmark touches them) and runs
// its dynamic-size Schur eliminator instead of <2, 3, 6>.
class WindowSolveStorage {
 public:
  // A copy of the block of `size` values at `block` (the next one in the array).
  void Add(double* block, int size) {
    offsets_.push_back(values_.size());
    sizes_.push_back(size);
    original_.push_back(block);
    values_.insert(values_.end(), block, block + size);
  }
  void Finish() {
    for (size_t i = 0; i < original_.size(); ++i) remap_[original_[i]] = values_.data() + offsets_[i];
  }
  double* At(double* original) const { return remap_.at(original); }
  std::vector<double*> At(const std::vector<double*>& blocks) const {
    std::vector<double*> out;
    out.reserve(blocks.size());
    for (double* b : blocks) out.push_back(At(b));
    return out;
  }
  void CopyBack() const {
    for (size_t i = 0; i < original_.size(); ++i)
      std::copy_n(values_.data() + offsets_[i], sizes_[i], original_[i]);
  }

 private:
  std::vector<double> values_;
  std::vector<size_t> offsets_;
  std::vector<int> sizes_;
  std::vector<double*> original_;
  std::unordered_map<const double*, double*> remap_;
};

}  // namespace

void SlidingWindow::Solve(Graph* graph, WindowStats* stats) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  internal::PoseManifold manifold;
  // Visual-only windows keep Ceres' own (stable) ordering on the graph's blocks, as before.
  const bool inertial = !graph->speed_bias.empty();
  WindowSolveStorage storage;
  if (inertial) {
    for (auto& [id, block] : graph->poses) storage.Add(block.data(), 7);
    for (auto& [id, block] : graph->speed_bias) storage.Add(block.data(), 9);
    for (auto& [lid, p] : graph->points) storage.Add(p.data(), 3);
    storage.Finish();
  }
  auto at = [&](double* block) { return inertial ? storage.At(block) : block; };
  for (auto& [id, block] : graph->poses) {
    problem.AddParameterBlock(at(block.data()), 7, &manifold);
    if (gauge_fixed_ && id == gauge_keyframe_) problem.SetParameterBlockConstant(at(block.data()));
  }
  for (const ResidualBlock& r : graph->residuals)
    problem.AddResidualBlock(r.cost.get(), r.loss, inertial ? storage.At(r.parameters) : r.parameters);

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  // Visual only: no explicit ParameterBlockOrdering (its groups are sets ordered by pointer value,
  // which on the graph's map nodes makes the pose order, and the rounding, depend on heap
  // addresses). Visual-inertial: landmarks first on the contiguous copy (WindowSolveStorage).
  if (inertial) {
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (auto& [lid, p] : graph->points)
      if (problem.HasParameterBlock(at(p.data()))) ordering->AddElementToGroup(at(p.data()), 0);
    for (auto& [id, block] : graph->poses) ordering->AddElementToGroup(at(block.data()), 1);
    for (auto& [id, block] : graph->speed_bias)
      if (problem.HasParameterBlock(at(block.data()))) ordering->AddElementToGroup(at(block.data()), 1);
    so.linear_solver_ordering = ordering;
  }
  so.max_num_iterations = options_.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  stats->ceres_iterations = static_cast<int>(summary.iterations.size());
  stats->initial_cost = summary.initial_cost;
  stats->final_cost = summary.final_cost;
  if (inertial) storage.CopyBack();
  if (summary.IsSolutionUsable()) {
    for (const auto& [id, block] : graph->poses) poses_[id] = FromArray(block.data());
    for (const auto& [lid, p] : graph->points) landmarks_[lid].p_world = p;
    for (const auto& [id, sb] : graph->speed_bias) speed_bias_[id] = sb;
  } else {
    // The graph keeps describing the window (it is linearized again for marginalization).
    for (auto& [id, block] : graph->poses) block = ToArray(poses_.at(id));
    for (auto& [lid, p] : graph->points) p = landmarks_.at(lid).p_world;
    for (auto& [id, sb] : graph->speed_bias) sb = speed_bias_.at(id);
  }
}

// Outlier observations (and landmarks left without any) leave the window.
void SlidingWindow::RemoveOutliers(const Graph& graph, WindowStats* stats) {
  const double thr = options_.outlier_threshold_px / focal_px_;
  auto outlier = [&](const Landmark& l, const Observation& o) {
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
  };
  for (auto it = landmarks_.begin(); it != landmarks_.end();) {
    Landmark& l = it->second;
    if (graph.points.count(it->first) == 0) {
      ++it;
      continue;
    }
    auto& obs = l.observations;
    const size_t before = obs.size();
    obs.erase(std::remove_if(obs.begin(), obs.end(), [&](const Observation& o) { return outlier(l, o); }), obs.end());
    stats->removed_outliers += static_cast<int>(before - obs.size());
    if (obs.empty()) {
      it = landmarks_.erase(it);
    } else {
      ++it;
    }
  }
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
  speed_bias_.erase(id);
  imu_factors_.erase(id);
  if (gauge_fixed_ && id == gauge_keyframe_) {
    // Hold the gauge with the next keyframe.
    gauge_keyframe_ = poses_.begin()->first;
  }
}

// The oldest keyframe is marginalized with the landmarks it observes (and all their factors) and
// the previous prior; what the eliminated factors touched keeps a new linear prior.
void SlidingWindow::MarginalizeOldest(Graph* graph) {
  const uint64_t oldest = poses_.begin()->first;
  AddFactors(graph);  // the outliers are gone: list the factors again
  internal::MarginalizationProblem problem;
  std::unordered_map<const double*, uint64_t> pose_id, speed_bias_id;
  for (auto& [id, block] : graph->poses) {
    const bool constant = gauge_fixed_ && id == gauge_keyframe_;
    problem.blocks[block.data()] = {7, 6, constant};
    pose_id[block.data()] = id;
    if (id == oldest) {
      problem.dense.push_back(block.data());
    } else if (!constant) {
      problem.kept.push_back(block.data());
    }
  }
  // Speed-bias blocks after the poses (the prior's column order: poses, then speed-bias).
  for (auto& [id, block] : graph->speed_bias) {
    problem.blocks[block.data()] = {9, 9, false};
    speed_bias_id[block.data()] = id;
    if (id == oldest) {
      problem.dense.push_back(block.data());
    } else {
      problem.kept.push_back(block.data());
    }
  }
  for (auto& [lid, p] : graph->points) {
    problem.blocks[p.data()] = {3, 3, false};
    const auto l = landmarks_.find(lid);
    if (l == landmarks_.end() || !Eligible(l->second, options_.use_depth_residuals)) continue;
    const auto& obs = l->second.observations;
    if (std::any_of(obs.begin(), obs.end(), [&](const Observation& o) { return o.keyframe_id == oldest; }))
      problem.points.push_back(p.data());
  }
  internal::MarginalPrior marginal = internal::Marginalize(graph->residuals, problem);

  auto new_prior = std::make_unique<Prior>();
  for (double* block : marginal.blocks) {
    if (const auto sb = speed_bias_id.find(block); sb != speed_bias_id.end()) {
      new_prior->speed_bias_ids.push_back(sb->second);
      new_prior->linear.lin_vectors.emplace_back(speed_bias_.at(sb->second));
      continue;
    }
    const uint64_t id = pose_id.at(block);
    new_prior->ids.push_back(id);
    new_prior->linear.lin.push_back(poses_.at(id));
  }
  new_prior->linear.J = std::move(marginal.J);
  new_prior->linear.r0 = std::move(marginal.r0);
  retired_.emplace_back(oldest, poses_.at(oldest));
  poses_.erase(oldest);
  RemoveObservationsOf(oldest);
  speed_bias_.erase(oldest);
  imu_factors_.erase(oldest);
  gauge_fixed_ = false;
  prior_ = new_prior->ids.empty() && new_prior->speed_bias_ids.empty() ? nullptr : std::move(new_prior);
  if (prior_ == nullptr && !poses_.empty()) {
    // Nothing linked the marginalized keyframe to the rest: hold the gauge with the next one.
    gauge_keyframe_ = poses_.begin()->first;
    gauge_fixed_ = true;
  }
}

}  // namespace semslam::vio
