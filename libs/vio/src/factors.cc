#include "semslam/vio/factors.h"

#include <Eigen/Eigenvalues>

#include "semslam/core/check.h"

#include "semslam/core/so3.h"

namespace semslam::vio {

Rigid3d BoxPlus(const Rigid3d& x, const Vector6d& delta) {
  return Rigid3d(x.rotation * ExpSO3(delta.tail<3>()), x.translation + delta.head<3>());
}

Vector6d BoxMinus(const Rigid3d& a, const Rigid3d& b) {
  Vector6d d;
  d.head<3>() = a.translation - b.translation;
  d.tail<3>() = LogSO3(b.rotation.conjugate() * a.rotation);
  return d;
}

Eigen::Vector3d PointInCamera(const Rigid3d& world_from_cam, const Eigen::Vector3d& p_world,
                              Eigen::Matrix<double, 3, 6>* d_pose, Eigen::Matrix3d* d_point) {
  const Eigen::Matrix3d Rt = world_from_cam.rotation.toRotationMatrix().transpose();
  const Eigen::Vector3d p_c = Rt * (p_world - world_from_cam.translation);
  if (d_pose != nullptr) {
    d_pose->leftCols<3>() = -Rt;
    d_pose->rightCols<3>() = Hat(p_c);
  }
  if (d_point != nullptr) *d_point = Rt;
  return p_c;
}

bool ReprojectionResidual(const Rigid3d& world_from_cam, const Eigen::Vector3d& p_world, const Eigen::Vector2d& xy_obs,
                          double sqrt_info, Eigen::Vector2d* residual, Matrix26d* d_pose, Matrix23d* d_point,
                          double min_z) {
  Eigen::Matrix<double, 3, 6> dp_dpose;
  Eigen::Matrix3d dp_dpoint;
  const bool want = d_pose != nullptr || d_point != nullptr;
  const Eigen::Vector3d p = PointInCamera(world_from_cam, p_world, want ? &dp_dpose : nullptr, want ? &dp_dpoint : nullptr);
  if (p.z() < min_z) return false;
  const double iz = 1.0 / p.z();
  *residual = sqrt_info * (Eigen::Vector2d(p.x() * iz, p.y() * iz) - xy_obs);
  if (want) {
    Matrix23d dproj;
    dproj << iz, 0, -p.x() * iz * iz, 0, iz, -p.y() * iz * iz;
    dproj *= sqrt_info;
    if (d_pose != nullptr) *d_pose = dproj * dp_dpose;
    if (d_point != nullptr) *d_point = dproj * dp_dpoint;
  }
  return true;
}

void DepthResidual(const Rigid3d& world_from_cam, const Eigen::Vector3d& p_world, double depth_obs, double inv_sigma,
                   double* residual, Matrix16d* d_pose, Matrix13d* d_point) {
  Eigen::Matrix<double, 3, 6> dp_dpose;
  Eigen::Matrix3d dp_dpoint;
  const bool want = d_pose != nullptr || d_point != nullptr;
  const Eigen::Vector3d p = PointInCamera(world_from_cam, p_world, want ? &dp_dpose : nullptr, want ? &dp_dpoint : nullptr);
  *residual = inv_sigma * (p.z() - depth_obs);
  if (d_pose != nullptr) *d_pose = inv_sigma * dp_dpose.row(2);
  if (d_point != nullptr) *d_point = inv_sigma * dp_dpoint.row(2);
}

void SchurMarginalize(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, int m, Eigen::MatrixXd* H_out,
                      Eigen::VectorXd* g_out, double eps) {
  SEMSLAM_CHECK_EQ(H.rows(), H.cols());
  SEMSLAM_CHECK_EQ(g.size(), H.rows());
  SEMSLAM_CHECK(m >= 0 && m <= H.rows());
  const int n = static_cast<int>(H.rows());
  const int r = n - m;
  const Eigen::MatrixXd Hmm = 0.5 * (H.topLeftCorner(m, m) + H.topLeftCorner(m, m).transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hmm);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double max_ev = ev.size() > 0 ? ev.maxCoeff() : 0.0;
  Eigen::VectorXd inv_ev(ev.size());
  for (int i = 0; i < ev.size(); ++i) inv_ev[i] = ev[i] > eps * std::max(1.0, max_ev) ? 1.0 / ev[i] : 0.0;
  const Eigen::MatrixXd Hmm_inv = es.eigenvectors() * inv_ev.asDiagonal() * es.eigenvectors().transpose();
  const Eigen::MatrixXd Hrm = H.bottomLeftCorner(r, m);
  *H_out = H.bottomRightCorner(r, r) - Hrm * Hmm_inv * Hrm.transpose();
  *g_out = g.tail(r) - Hrm * Hmm_inv * g.head(m);
}

void PriorFromHessian(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, Eigen::MatrixXd* J, Eigen::VectorXd* r0,
                      double eps) {
  SEMSLAM_CHECK_EQ(H.rows(), H.cols());
  SEMSLAM_CHECK_EQ(g.size(), H.rows());
  const Eigen::MatrixXd Hs = 0.5 * (H + H.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hs);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double max_ev = ev.size() > 0 ? std::max(ev.maxCoeff(), 0.0) : 0.0;
  Eigen::VectorXd s(ev.size()), s_inv(ev.size());
  for (int i = 0; i < ev.size(); ++i) {
    const bool keep = ev[i] > eps * std::max(max_ev, 1e-30);
    s[i] = keep ? std::sqrt(ev[i]) : 0.0;
    s_inv[i] = keep ? 1.0 / std::sqrt(ev[i]) : 0.0;
  }
  *J = s.asDiagonal() * es.eigenvectors().transpose();
  *r0 = s_inv.asDiagonal() * es.eigenvectors().transpose() * g;
}

}  // namespace semslam::vio
