#include "window_factors.h"

#include <algorithm>

#include "semslam/core/check.h"
#include "semslam/core/so3.h"
#include "semslam/vio/factors.h"

namespace semslam::vio::internal {

Pose7 ToArray(const Rigid3d& p) {
  const Eigen::Quaterniond q = p.rotation.normalized();
  return {p.translation.x(), p.translation.y(), p.translation.z(), q.x(), q.y(), q.z(), q.w()};
}

Rigid3d FromArray(const double* a) {
  return Rigid3d(Eigen::Quaterniond(a[6], a[3], a[4], a[5]), Eigen::Vector3d(a[0], a[1], a[2]));
}

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  Vector6d d;
  for (int i = 0; i < 6; ++i) d[i] = delta[i];
  const Pose7 out = ToArray(BoxPlus(FromArray(x), d));
  std::copy(out.begin(), out.end(), x_plus_delta);
  return true;
}

bool PoseManifold::PlusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topRows<6>().setIdentity();
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Vector6d d = BoxMinus(FromArray(y), FromArray(x));
  for (int i = 0; i < 6; ++i) y_minus_x[i] = d[i];
  return true;
}

bool PoseManifold::MinusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.leftCols<6>().setIdentity();
  return true;
}

bool ReprojectionCost::Evaluate(double const* const* params, double* residuals, double** jacobians) const {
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

bool DepthCost::Evaluate(double const* const* params, double* residuals, double** jacobians) const {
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

void LinearPrior::Linearize(const std::vector<Rigid3d>& poses, Eigen::VectorXd* r,
                            std::vector<Eigen::MatrixXd>* jac) const {
  SEMSLAM_CHECK_EQ(poses.size(), lin.size());
  Eigen::VectorXd dx(6 * lin.size());
  if (jac != nullptr) jac->resize(lin.size());
  for (size_t i = 0; i < lin.size(); ++i) {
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

PriorCost::PriorCost(const LinearPrior& prior) : prior_(prior) {
  for (size_t i = 0; i < prior.lin.size(); ++i) mutable_parameter_block_sizes()->push_back(7);
  set_num_residuals(static_cast<int>(prior.r0.size()));
}

bool PriorCost::Evaluate(double const* const* params, double* residuals, double** jacobians) const {
  std::vector<Rigid3d> poses(prior_.lin.size());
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

}  // namespace semslam::vio::internal
