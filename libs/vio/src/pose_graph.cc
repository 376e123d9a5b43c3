// Keyframe pose graph (odometry + loop edges) in Ceres: 6-DoF, or 4-DoF (x, y, z and a yaw about
// gravity per keyframe) when gravity is known.
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>
#include <memory>

#include "semslam/vio/loop_closure.h"

namespace semslam::vio {

Status PoseGraphOptions::Check() const {
  if (!(odometry_sigma_m > 0 && odometry_sigma_rad > 0 && loop_sigma_m > 0 && loop_sigma_rad > 0 &&
        segment_sigma_m > 0 && segment_sigma_rad > 0))
    return InvalidArgument("pose graph sigmas must be > 0");
  if (!(loop_huber > 0)) return InvalidArgument("pose graph loop_huber must be > 0");
  if (max_iterations < 1) return InvalidArgument("pose graph max_iterations must be >= 1");
  return Status::Ok();
}

namespace {

// Residual of a relative-pose measurement i_from_j between world_from_i and world_from_j:
// [2 vec(q_meas^-1 q_i^-1 q_j) / sigma_r, (R_i^T (t_j - t_i) - t_meas) / sigma_t].
template <typename T>
void PoseGraphRelativeResidual(const Eigen::Quaternion<T>& qi, const Eigen::Matrix<T, 3, 1>& ti,
                               const Eigen::Quaternion<T>& qj, const Eigen::Matrix<T, 3, 1>& tj,
                               const Rigid3d& measured, double sigma_t, double sigma_r, T* residual) {
  const Eigen::Quaternion<T> qi_inv = qi.conjugate();
  const Eigen::Quaternion<T> q_est = qi_inv * qj;
  const Eigen::Matrix<T, 3, 1> t_est = qi_inv * (tj - ti);
  const Eigen::Quaternion<T> dq = measured.rotation.conjugate().cast<T>() * q_est;
  const Eigen::Matrix<T, 3, 1> dt = t_est - measured.translation.cast<T>();
  for (int k = 0; k < 3; ++k) {
    residual[k] = T(2.0) * dq.vec()[k] / T(sigma_r);
    residual[3 + k] = dt[k] / T(sigma_t);
  }
}

struct PoseGraphEdge6 {
  Rigid3d measured;
  double sigma_t, sigma_r;
  template <typename T>
  bool operator()(const T* qi, const T* ti, const T* qj, const T* tj, T* residual) const {
    PoseGraphRelativeResidual(Eigen::Quaternion<T>(qi[3], qi[0], qi[1], qi[2]), Eigen::Matrix<T, 3, 1>(ti[0], ti[1], ti[2]),
                              Eigen::Quaternion<T>(qj[3], qj[0], qj[1], qj[2]), Eigen::Matrix<T, 3, 1>(tj[0], tj[1], tj[2]),
                              measured, sigma_t, sigma_r, residual);
    return true;
  }
};

// 4-DoF: world_from_k rotation = AngleAxis(yaw_k, gravity) * (odometry rotation of k).
struct PoseGraphEdge4 {
  Rigid3d measured;
  Eigen::Quaterniond qi0, qj0;
  Eigen::Vector3d axis;
  double sigma_t, sigma_r;
  template <typename T>
  Eigen::Quaternion<T> Rotation(const T& yaw, const Eigen::Quaterniond& q0) const {
    const T s = ceres::sin(yaw / T(2.0));
    const Eigen::Quaternion<T> q_yaw(ceres::cos(yaw / T(2.0)), s * T(axis.x()), s * T(axis.y()), s * T(axis.z()));
    return q_yaw * q0.cast<T>();
  }
  template <typename T>
  bool operator()(const T* yi, const T* ti, const T* yj, const T* tj, T* residual) const {
    PoseGraphRelativeResidual(Rotation(yi[0], qi0), Eigen::Matrix<T, 3, 1>(ti[0], ti[1], ti[2]), Rotation(yj[0], qj0),
                              Eigen::Matrix<T, 3, 1>(tj[0], tj[1], tj[2]), measured, sigma_t, sigma_r, residual);
    return true;
  }
};

}  // namespace

Expected<PoseGraphResult> OptimizePoseGraph(const std::vector<Rigid3d>& world_from_keyframe,
                                            const std::vector<LoopConstraint>& loops,
                                            const std::optional<Eigen::Vector3d>& gravity_world,
                                            const PoseGraphOptions& options,
                                            const std::vector<size_t>& segment_starts) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  const size_t n = world_from_keyframe.size();
  for (const LoopConstraint& l : loops)
    if (l.query >= n || l.match >= n) return InvalidArgument("pose graph: loop edge references a missing keyframe");
  PoseGraphResult result;
  result.world_from_keyframe = world_from_keyframe;
  if (n < 2 || loops.empty()) return result;
  const bool four_dof = gravity_world.has_value() && gravity_world->norm() > 0;
  const Eigen::Vector3d axis = four_dof ? Eigen::Vector3d(gravity_world->normalized()) : Eigen::Vector3d::UnitZ();
  std::vector<std::array<double, 4>> q(n);  // x y z w (6-DoF)
  std::vector<double> yaw(n, 0.0);         // 4-DoF
  std::vector<std::array<double, 3>> t(n);
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Quaterniond& r = world_from_keyframe[k].rotation;
    q[k] = {r.x(), r.y(), r.z(), r.w()};
    for (int a = 0; a < 3; ++a) t[k][a] = world_from_keyframe[k].translation[a];
  }
  ceres::Problem problem;
  auto add_edge = [&](size_t i, size_t j, const Rigid3d& i_from_j, double st, double sr, ceres::LossFunction* loss) {
    if (four_dof) {
      auto* cost = new ceres::AutoDiffCostFunction<PoseGraphEdge4, 6, 1, 3, 1, 3>(new PoseGraphEdge4{
          i_from_j, world_from_keyframe[i].rotation, world_from_keyframe[j].rotation, axis, st, sr});
      problem.AddResidualBlock(cost, loss, &yaw[i], t[i].data(), &yaw[j], t[j].data());
    } else {
      auto* cost = new ceres::AutoDiffCostFunction<PoseGraphEdge6, 6, 4, 3, 4, 3>(new PoseGraphEdge6{i_from_j, st, sr});
      problem.AddResidualBlock(cost, loss, q[i].data(), t[i].data(), q[j].data(), t[j].data());
    }
  };
  std::vector<char> starts(n, 0);
  for (const size_t k : segment_starts)
    if (k < n) starts[k] = 1;
  for (size_t k = 0; k + 1 < n; ++k) {
    const bool gap = starts[k + 1] != 0;
    add_edge(k, k + 1, world_from_keyframe[k].Inverse() * world_from_keyframe[k + 1],
             gap ? options.segment_sigma_m : options.odometry_sigma_m,
             gap ? options.segment_sigma_rad : options.odometry_sigma_rad, nullptr);
  }
  for (const LoopConstraint& l : loops)
    add_edge(l.match, l.query, l.match_from_query, options.loop_sigma_m, options.loop_sigma_rad,
             new ceres::HuberLoss(options.loop_huber));
  for (size_t k = 0; k < n; ++k) {
    if (!four_dof) problem.SetManifold(q[k].data(), new ceres::EigenQuaternionManifold);
  }
  problem.SetParameterBlockConstant(four_dof ? &yaw[0] : q[0].data());
  problem.SetParameterBlockConstant(t[0].data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = options.max_iterations;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (summary.termination_type == ceres::FAILURE)
    return AlgorithmFailed("pose graph: " + summary.message);
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  for (size_t k = 0; k < n; ++k) {
    Rigid3d& p = result.world_from_keyframe[k];
    if (four_dof) {
      p.rotation = (Eigen::AngleAxisd(yaw[k], axis) * world_from_keyframe[k].rotation).normalized();
    } else {
      p.rotation = Eigen::Quaterniond(q[k][3], q[k][0], q[k][1], q[k][2]).normalized();
    }
    p.translation = Eigen::Vector3d(t[k][0], t[k][1], t[k][2]);
  }
  return result;
}

}  // namespace semslam::vio
