#include "semslam/core/alignment.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace semslam {

Expected<Sim3d> UmeyamaAlignment(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y,
                                 bool with_scale, bool require_rotation) {
  const size_t n = x.size();
  const std::string kind = with_scale ? "Sim(3)" : "SE(3)";
  if (n != y.size()) return InvalidArgument("Umeyama: point sets differ in size");
  if (n < 3)
    return FailedPrecondition("too few pairs for " + kind + " alignment: need at least 3, have " + std::to_string(n));
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (size_t i = 0; i < n; ++i) {
    src.col(static_cast<Eigen::Index>(i)) = x[i];
    dst.col(static_cast<Eigen::Index>(i)) = y[i];
  }
  // The degeneracy tests look at the same quantities Eigen::umeyama decomposes: the spread of the
  // x points and the singular values of the cross-covariance.
  const Eigen::Vector3d mx = src.rowwise().mean();
  const Eigen::Matrix3Xd xc = src.colwise() - mx;
  const double spread = std::sqrt(xc.squaredNorm() / static_cast<double>(n));
  if (with_scale) {
    const double extent = std::max(spread, mx.norm() * 1e-12);
    if (!(spread > 1e-12) || !(spread > extent * 1e-9))
      return FailedPrecondition("degenerate geometry for Sim(3) alignment: the " + std::to_string(n) +
                                " estimate positions coincide (spread " + std::to_string(spread) +
                                " m), so the scale is undetermined");
  }
  if (require_rotation) {
    const Eigen::Matrix3d cov = (dst.colwise() - dst.rowwise().mean()) * xc.transpose() / static_cast<double>(n);
    const Eigen::Vector3d d = Eigen::JacobiSVD<Eigen::Matrix3d>(cov).singularValues();
    if (!(d(1) > 1e-10 * d(0)))
      return FailedPrecondition("degenerate geometry for " + kind + " alignment: the " + std::to_string(n) +
                                " paired positions are collinear (singular values " + std::to_string(d(0)) + ", " +
                                std::to_string(d(1)) + ", " + std::to_string(d(2)) +
                                "), the rotation about the line is undetermined");
  }
  const Eigen::Matrix4d t = Eigen::umeyama(src, dst, with_scale);
  if (!t.allFinite()) return FailedPrecondition(kind + " alignment is not finite (non-finite input positions?)");
  const Eigen::Matrix3d sr = t.topLeftCorner<3, 3>();
  const double scale = with_scale ? std::cbrt(sr.determinant()) : 1.0;
  Sim3d out;
  out.scale = scale;
  out.rotation = Eigen::Quaterniond(Eigen::Matrix3d(sr / scale)).normalized();
  out.translation = t.topRightCorner<3, 1>();
  return out;
}

}  // namespace semslam
