#include "window_factors.h"

#include <algorithm>
#include <utility>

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

namespace {

// The IMU pose world_from_cam * cam_from_imu, and d(its tangent) / d(the camera pose's tangent):
// dt_imu = dt_cam - R_wc [t_ci]x dphi_cam, dphi_imu = R_ci^T dphi_cam.
Rigid3d ImuCostImuPose(const double* pose7, const Rigid3d& cam_from_imu, Eigen::Matrix<double, 6, 6>* d_cam) {
  const Rigid3d world_from_cam = FromArray(pose7);
  d_cam->setIdentity();
  d_cam->block<3, 3>(0, 3) = -world_from_cam.rotation.toRotationMatrix() * Hat(cam_from_imu.translation);
  d_cam->block<3, 3>(3, 3) = cam_from_imu.rotation.toRotationMatrix().transpose();
  return world_from_cam * cam_from_imu;
}

ImuState ImuCostState(const Rigid3d& world_from_imu, const double* sb) {
  ImuState s;
  s.world_from_imu = world_from_imu;
  s.velocity_world = Eigen::Vector3d(sb[0], sb[1], sb[2]);
  s.bias.gyro = Eigen::Vector3d(sb[3], sb[4], sb[5]);
  s.bias.accel = Eigen::Vector3d(sb[6], sb[7], sb[8]);
  return s;
}

}  // namespace

ImuCost::ImuCost(ImuPreintegration preintegration, const Eigen::Vector3d& gravity_world, const Rigid3d& imu_from_cam)
    : pre_(std::move(preintegration)),
      gravity_(gravity_world),
      cam_from_imu_(imu_from_cam.Inverse()),
      sqrt_info_(pre_.SqrtInformation()) {}

bool ImuCost::Evaluate(double const* const* params, double* residuals, double** jacobians) const {
  Eigen::Matrix<double, 6, 6> Mi, Mj;
  const ImuState si = ImuCostState(ImuCostImuPose(params[0], cam_from_imu_, &Mi), params[1]);
  const ImuState sj = ImuCostState(ImuCostImuPose(params[2], cam_from_imu_, &Mj), params[3]);
  ImuResidualJacobians J;
  const bool want = jacobians != nullptr;
  const Vector15d r = ImuResidual(pre_, si, sj, gravity_, want ? &J : nullptr);
  Eigen::Map<Vector15d> res(residuals);
  res = sqrt_info_ * r;
  if (!want) return true;
  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 15, 7, Eigen::RowMajor>> Jp(jacobians[0]);
    Jp.leftCols<6>() = sqrt_info_ * J.pose_i * Mi;
    Jp.col(6).setZero();
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 15, 9, Eigen::RowMajor>> Js(jacobians[1]);
    Js = sqrt_info_ * J.speed_bias_i;
  }
  if (jacobians[2] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 15, 7, Eigen::RowMajor>> Jp(jacobians[2]);
    Jp.leftCols<6>() = sqrt_info_ * J.pose_j * Mj;
    Jp.col(6).setZero();
  }
  if (jacobians[3] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 15, 9, Eigen::RowMajor>> Js(jacobians[3]);
    Js = sqrt_info_ * J.speed_bias_j;
  }
  return true;
}

void LinearPrior::Linearize(const std::vector<Rigid3d>& poses, Eigen::VectorXd* r,
                            std::vector<Eigen::MatrixXd>* jac) const {
  SEMSLAM_CHECK(lin_vectors.empty());
  Linearize(poses, {}, r, jac);
}

void LinearPrior::Linearize(const std::vector<Rigid3d>& poses, const std::vector<Eigen::VectorXd>& vectors,
                            Eigen::VectorXd* r, std::vector<Eigen::MatrixXd>* jac) const {
  SEMSLAM_CHECK_EQ(poses.size(), lin.size());
  SEMSLAM_CHECK_EQ(vectors.size(), lin_vectors.size());
  Eigen::VectorXd dx(J.cols());
  if (jac != nullptr) jac->resize(lin.size() + lin_vectors.size());
  for (size_t i = 0; i < lin.size(); ++i) {
    const Vector6d d = BoxMinus(poses[i], lin[i]);
    dx.segment<6>(6 * i) = d;
    if (jac != nullptr) {
      Eigen::MatrixXd Ji = J.middleCols(6 * i, 6);
      Ji.rightCols(3) = Ji.rightCols(3) * RightJacobianInverseSO3(d.tail<3>());
      (*jac)[i] = Ji;
    }
  }
  Eigen::Index col = static_cast<Eigen::Index>(6 * lin.size());
  for (size_t k = 0; k < lin_vectors.size(); ++k) {
    const Eigen::Index n = lin_vectors[k].size();
    SEMSLAM_CHECK_EQ(vectors[k].size(), n);
    dx.segment(col, n) = vectors[k] - lin_vectors[k];
    if (jac != nullptr) (*jac)[lin.size() + k] = J.middleCols(col, n);
    col += n;
  }
  SEMSLAM_CHECK_EQ(col, J.cols());
  *r = r0 + J * dx;
}

PriorCost::PriorCost(const LinearPrior& prior) : prior_(prior) {
  for (size_t i = 0; i < prior.lin.size(); ++i) mutable_parameter_block_sizes()->push_back(7);
  for (const Eigen::VectorXd& v : prior.lin_vectors) mutable_parameter_block_sizes()->push_back(static_cast<int>(v.size()));
  set_num_residuals(static_cast<int>(prior.r0.size()));
}

bool PriorCost::Evaluate(double const* const* params, double* residuals, double** jacobians) const {
  const size_t np = prior_.lin.size();
  std::vector<Rigid3d> poses(np);
  for (size_t i = 0; i < np; ++i) poses[i] = FromArray(params[i]);
  std::vector<Eigen::VectorXd> vectors(prior_.lin_vectors.size());
  for (size_t k = 0; k < vectors.size(); ++k)
    vectors[k] = Eigen::Map<const Eigen::VectorXd>(params[np + k], prior_.lin_vectors[k].size());
  Eigen::VectorXd r;
  std::vector<Eigen::MatrixXd> jac;
  prior_.Linearize(poses, vectors, &r, jacobians != nullptr ? &jac : nullptr);
  const int m = static_cast<int>(r.size());
  Eigen::Map<Eigen::VectorXd>(residuals, m) = r;
  if (jacobians != nullptr) {
    for (size_t i = 0; i < np; ++i) {
      if (jacobians[i] == nullptr) continue;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>> J(jacobians[i], m, 7);
      J.leftCols<6>() = jac[i];
      J.col(6).setZero();
    }
    for (size_t k = 0; k < vectors.size(); ++k) {
      if (jacobians[np + k] == nullptr) continue;
      const Eigen::Index n = prior_.lin_vectors[k].size();
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(jacobians[np + k], m, n) =
          jac[np + k];
    }
  }
  return true;
}

}  // namespace semslam::vio::internal
