// Marginalization over a list of residual blocks (internal to libs/vio; tests include it), in the
// manner of VINS-Mono's MarginalizationInfo / ResidualBlockInfo: the factors are the same
// ceres::CostFunction objects the window hands to Ceres; each one touching a marginalized
// parameter block is evaluated (CostFunction::Evaluate) at the current parameter values, weighted
// by its robust loss (IRLS weight rho'(|r|^2), as the window always did), accumulated into the
// Gauss-Newton system, and the marginalized blocks are eliminated by Schur complement. The
// result is a linear prior on the remaining blocks the eliminated factors touched.
//
// Parameter blocks: tangent Jacobian = the first `tangent` columns of the ambient Jacobian (the
// PoseManifold convention, window_factors.h; plain blocks have tangent == ambient). Constant blocks
// get no columns. Marginalized points (3-dof landmarks) are eliminated one at a time (the arrow
// structure of visual factors): every factor has at most one of them, and their other blocks are
// 6-dof poses. The other marginalized blocks (the oldest keyframe) are eliminated together after.
#pragma once

#include <memory>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <ceres/ceres.h>

namespace semslam::vio::internal {

// One factor: a cost, its robust loss (nullptr = none, not owned) and its parameter blocks.
struct ResidualBlock {
  std::unique_ptr<ceres::CostFunction> cost;
  ceres::LossFunction* loss = nullptr;
  std::vector<double*> parameters;
  // The previous marginalization prior: always linearized into the next prior (which replaces
  // it), whether or not it touches a marginalized block.
  bool is_prior = false;
};

struct ParameterBlockInfo {
  int ambient = 0;
  int tangent = 0;
  bool constant = false;
};

struct MarginalizationProblem {
  std::unordered_map<const double*, ParameterBlockInfo> blocks;  // every block of `residuals`
  std::vector<double*> points;  // marginalized, eliminated one at a time (3-dof, in this order)
  std::vector<double*> dense;   // marginalized together after the points (e.g. the oldest pose)
  std::vector<double*> kept;    // the other non-constant blocks, in the prior's order
};

// Linear prior 1/2 |r0 + J dx|^2 on `blocks` (the kept blocks an eliminated factor touched, in
// MarginalizationProblem::kept order); dx stacks the blocks' tangent increments.
struct MarginalPrior {
  std::vector<double*> blocks;
  Eigen::MatrixXd J;
  Eigen::VectorXd r0;
};

// Hessian and gradient of the marginalized system on the kept blocks (rows: kept blocks in order,
// each `tangent` wide), and which kept blocks an eliminated factor touched.
struct MarginalSystem {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  std::vector<char> touched;  // per kept block
};

MarginalSystem MarginalizeSystem(const std::vector<ResidualBlock>& residuals, const MarginalizationProblem& problem);
// MarginalizeSystem restricted to the touched blocks, as a prior (PriorFromHessian).
MarginalPrior Marginalize(const std::vector<ResidualBlock>& residuals, const MarginalizationProblem& problem);

}  // namespace semslam::vio::internal
