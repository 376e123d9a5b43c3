#include "semslam/core/camera.h"

#include <cmath>

#include <Eigen/LU>

namespace semslam {

const char* CameraModelName(CameraModel model) {
  switch (model) {
    case CameraModel::kPinhole: return "pinhole";
    case CameraModel::kRadTan: return "radtan";
    case CameraModel::kEquidistant: return "equidistant";
  }
  return "unknown";
}

Expected<CameraModel> ParseCameraModel(const std::string& name) {
  if (name == "pinhole" || name == "PINHOLE") return CameraModel::kPinhole;
  if (name == "radtan" || name == "radial-tangential" || name == "OPENCV" || name == "plumb_bob")
    return CameraModel::kRadTan;
  if (name == "equidistant" || name == "equi" || name == "kannala_brandt" || name == "OPENCV_FISHEYE")
    return CameraModel::kEquidistant;
  return InvalidArgument("unknown camera model '" + name + "' (expected pinhole, radtan or equidistant)");
}

Camera Camera::Pinhole(int width, int height, double fx, double fy, double cx, double cy) {
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = fx;
  c.fy = fy;
  c.cx = cx;
  c.cy = cy;
  return c;
}

Status Camera::Check() const {
  if (width <= 0 || height <= 0)
    return InvalidArgument("camera size must be positive, got " + std::to_string(width) + "x" +
                           std::to_string(height));
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy))
    return InvalidArgument("camera focal lengths must be positive and finite, got fx=" + std::to_string(fx) +
                           " fy=" + std::to_string(fy));
  if (!std::isfinite(cx) || !std::isfinite(cy)) return InvalidArgument("camera principal point is not finite");
  for (double d : distortion)
    if (!std::isfinite(d)) return InvalidArgument("camera distortion coefficient is not finite");
  if (model == CameraModel::kEquidistant && distortion[4] != 0.0)
    return InvalidArgument("the equidistant camera model has 4 distortion coefficients (k1..k4), a fifth was given");
  return Status::Ok();
}

bool Camera::HasDistortion() const {
  if (model == CameraModel::kPinhole) return false;
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian) const {
  const double x = xy.x(), y = xy.y();
  if (model == CameraModel::kPinhole) {
    if (jacobian) jacobian->setIdentity();
    return xy;
  }
  if (model == CameraModel::kRadTan) {
    const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3], k3 = distortion[4];
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    if (jacobian) {
      const double dradial_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
      (*jacobian)(0, 0) = radial + x * dradial_dr2 * 2.0 * x + 2.0 * p1 * y + p2 * 6.0 * x;
      (*jacobian)(0, 1) = x * dradial_dr2 * 2.0 * y + 2.0 * p1 * x + p2 * 2.0 * y;
      (*jacobian)(1, 0) = y * dradial_dr2 * 2.0 * x + p1 * 2.0 * x + 2.0 * p2 * y;
      (*jacobian)(1, 1) = radial + y * dradial_dr2 * 2.0 * y + p1 * 6.0 * y + 2.0 * p2 * x;
    }
    return Eigen::Vector2d(xd, yd);
  }
  // Equidistant (Kannala-Brandt): theta_d = theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8).
  const double k1 = distortion[0], k2 = distortion[1], k3 = distortion[2], k4 = distortion[3];
  const double r = std::sqrt(x * x + y * y);
  if (r < 1e-12) {
    if (jacobian) jacobian->setIdentity();
    return xy;
  }
  const double theta = std::atan(r);
  const double t2 = theta * theta, t4 = t2 * t2, t6 = t4 * t2, t8 = t4 * t4;
  const double theta_d = theta * (1.0 + k1 * t2 + k2 * t4 + k3 * t6 + k4 * t8);
  const double s = theta_d / r;
  if (jacobian) {
    const double dtheta_dr = 1.0 / (1.0 + r * r);
    const double dthetad_dtheta = 1.0 + 3.0 * k1 * t2 + 5.0 * k2 * t4 + 7.0 * k3 * t6 + 9.0 * k4 * t8;
    const double ds_dr = (dthetad_dtheta * dtheta_dr * r - theta_d) / (r * r);
    const double dr_dx = x / r, dr_dy = y / r;
    (*jacobian)(0, 0) = s + x * ds_dr * dr_dx;
    (*jacobian)(0, 1) = x * ds_dr * dr_dy;
    (*jacobian)(1, 0) = y * ds_dr * dr_dx;
    (*jacobian)(1, 1) = s + y * ds_dr * dr_dy;
  }
  return Eigen::Vector2d(x * s, y * s);
}

std::optional<Eigen::Vector2d> Camera::Undistort(const Eigen::Vector2d& xy_distorted) const {
  if (!HasDistortion()) return xy_distorted;
  Eigen::Vector2d xy = xy_distorted;
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d residual = Distort(xy, &J) - xy_distorted;
    if (residual.squaredNorm() < 1e-24) return xy;
    const Eigen::Vector2d step = J.inverse() * residual;
    if (!step.allFinite()) return std::nullopt;
    xy -= step;
  }
  Eigen::Matrix2d J;
  if ((Distort(xy, &J) - xy_distorted).norm() < 1e-9) return xy;
  return std::nullopt;
}

std::optional<Eigen::Vector2d> Camera::Project(const Eigen::Vector3d& p, Eigen::Matrix<double, 2, 3>* jacobian) const {
  if (!(p.z() > 0)) return std::nullopt;
  const double inv_z = 1.0 / p.z();
  const Eigen::Vector2d xy(p.x() * inv_z, p.y() * inv_z);
  Eigen::Matrix2d J_dist;
  const Eigen::Vector2d xyd = Distort(xy, jacobian ? &J_dist : nullptr);
  if (jacobian) {
    Eigen::Matrix<double, 2, 3> J_xy;
    J_xy << inv_z, 0, -p.x() * inv_z * inv_z, 0, inv_z, -p.y() * inv_z * inv_z;
    Eigen::Matrix2d J_k;
    J_k << fx, 0, 0, fy;
    *jacobian = J_k * J_dist * J_xy;
  }
  return Eigen::Vector2d(fx * xyd.x() + cx, fy * xyd.y() + cy);
}

std::optional<Eigen::Vector3d> Camera::Unproject(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d xyd((uv.x() - cx) / fx, (uv.y() - cy) / fy);
  const auto xy = Undistort(xyd);
  if (!xy) return std::nullopt;
  return Eigen::Vector3d(xy->x(), xy->y(), 1.0);
}

std::optional<Eigen::Vector3d> Camera::Backproject(const Eigen::Vector2d& uv, double depth_m) const {
  const auto ray = Unproject(uv);
  if (!ray) return std::nullopt;
  return *ray * depth_m;
}

Camera Camera::Scaled(double f) const {
  Camera c = *this;
  c.width = static_cast<int>(std::lround(width * f));
  c.height = static_cast<int>(std::lround(height * f));
  c.fx = fx * f;
  c.fy = fy * f;
  // Pixel centres: (u + 0.5) scales, so cx' = (cx + 0.5) f - 0.5.
  c.cx = (cx + 0.5) * f - 0.5;
  c.cy = (cy + 0.5) * f - 0.5;
  return c;
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

}  // namespace semslam
