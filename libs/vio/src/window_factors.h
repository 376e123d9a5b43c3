// Ceres side of the sliding window (internal to libs/vio; tests include it): the pose parameter
// block and its manifold, and the cost functions of the window's factors. Every factor is one
// ceres::CostFunction here; the window lists its factors once (SlidingWindow's residual list) and
// that list both builds the Ceres problem and is linearized for marginalization (marginalization.h).
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <ceres/ceres.h>

#include "semslam/core/rigid3.h"
#include "semslam/vio/imu_preintegration.h"

namespace semslam::vio::internal {

using Pose7 = std::array<double, 7>;  // tx ty tz qx qy qz qw

Pose7 ToArray(const Rigid3d& pose);
Rigid3d FromArray(const double* a);

// t + dt, q * Exp(dphi). Cost functions return ambient Jacobians whose first six columns are the
// tangent Jacobian (and the last column zero), so PlusJacobian is [I6; 0] (the convention the
// marginalization relies on: tangent Jacobian = first TangentSize() ambient columns).
class PoseManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// Reprojection of a landmark (block 2: world point) into a keyframe (block 1: Pose7), whitened by
// sqrt_info (focal / sigma_px). A point behind the camera gives a zero residual and Jacobian.
class ReprojectionCost : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  ReprojectionCost(const Eigen::Vector2d& xy, double sqrt_info) : xy_(xy), sqrt_info_(sqrt_info) {}
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector2d xy_;
  double sqrt_info_;
};

// Measured depth of a landmark in a keyframe, whitened by 1 / sigma(depth). Two rows, the second
// always zero, so that every residual block of a landmark has 2 rows: Ceres' Schur eliminator then
// runs its fixed-size <2, 3, 6> specialization instead of the dynamic-size one (mixed 1- and 2-row
// blocks). The cost (and the Huber loss of the block) is unchanged.
class DepthCost : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  DepthCost(double depth, double inv_sigma) : depth_(depth), inv_sigma_(inv_sigma) {}
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override;

 private:
  double depth_, inv_sigma_;
};

// The IMU factor between keyframes i and j (blocks: Pose7 world_from_cam i, speed-bias i, Pose7
// j, speed-bias j; speed-bias = [v_world (3), b_g (3), b_a (3)] of the IMU): ImuResidual on the IMU
// poses world_from_cam * cam_from_imu, whitened by the preintegration's SqrtInformation. The
// pose Jacobians are mapped from the IMU pose's tangent to the camera pose's (PoseManifold).
// The deltas are corrected to first order; the window re-integrates (UpdateBias) between solves.
class ImuCost : public ceres::SizedCostFunction<15, 7, 9, 7, 9> {
 public:
  ImuCost(ImuPreintegration preintegration, const Eigen::Vector3d& gravity_world, const Rigid3d& imu_from_cam);
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override;

 private:
  ImuPreintegration pre_;
  Eigen::Vector3d gravity_;
  Rigid3d cam_from_imu_;
  Matrix15d sqrt_info_;
};

// Linear prior 1/2 |r0 + J dx|^2 left by marginalization on keyframe poses (dx_i = BoxMinus(x_i,
// lin_i), 6 columns each) followed by Euclidean blocks (the speed-bias blocks of the IMU factor:
// dx = x - lin, lin_vectors[k].size() columns each), in that column order.
struct LinearPrior {
  std::vector<Rigid3d> lin;                  // linearization points, one per pose block
  std::vector<Eigen::VectorXd> lin_vectors;  // linearization points of the Euclidean blocks
  Eigen::MatrixXd J;
  Eigen::VectorXd r0;

  // Residual and per-pose Jacobians (m x 6) at the given poses (a prior without Euclidean blocks).
  void Linearize(const std::vector<Rigid3d>& poses, Eigen::VectorXd* r, std::vector<Eigen::MatrixXd>* jac) const;
  // Residual and per-block tangent Jacobians (poses first, then the Euclidean blocks).
  void Linearize(const std::vector<Rigid3d>& poses, const std::vector<Eigen::VectorXd>& vectors, Eigen::VectorXd* r,
                 std::vector<Eigen::MatrixXd>* jac) const;
};

// The prior as a cost on its blocks: Pose7 for each entry of prior.lin, then one block of
// lin_vectors[k].size() values per Euclidean block.
class PriorCost : public ceres::CostFunction {
 public:
  explicit PriorCost(const LinearPrior& prior);
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override;

 private:
  LinearPrior prior_;  // a copy: the window replaces its prior only between solves
};

}  // namespace semslam::vio::internal
