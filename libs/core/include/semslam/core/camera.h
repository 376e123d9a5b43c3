// Camera models: pinhole, radial-tangential (OpenCV / Kalibr "radtan", k1 k2 p1 p2 [k3]: OpenCV's
// five-coefficient plumb_bob, as TUM RGB-D publishes its Kinects) and
// equidistant (Kannala-Brandt / Kalibr "equidistant", k1..k4). Camera axes: x right, y down,
// z forward (docs/conventions.md). Pixel (0,0) is the centre of the top-left pixel.
#pragma once

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "semslam/core/status.h"

namespace semslam {

enum class CameraModel { kPinhole, kRadTan, kEquidistant };

const char* CameraModelName(CameraModel model);
Expected<CameraModel> ParseCameraModel(const std::string& name);

struct Camera {
  CameraModel model = CameraModel::kPinhole;
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // radtan: k1 k2 p1 p2 k3 (OpenCV's order); equidistant: k1 k2 k3 k4 (the fifth is 0);
  // pinhole: unused (zeros).
  std::array<double, 5> distortion{0, 0, 0, 0, 0};

  static Camera Pinhole(int width, int height, double fx, double fy, double cx, double cy);

  // Explains what is wrong (non-positive focal, size, non-finite values).
  Status Check() const;
  bool HasDistortion() const;

  // Normalized image coordinates (x/z, y/z) -> distorted normalized coordinates, with the
  // 2x2 Jacobian d(distorted)/d(undistorted) when requested.
  Eigen::Vector2d Distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian = nullptr) const;
  // Inverse of Distort by Gauss-Newton; returns nullopt when it does not converge.
  std::optional<Eigen::Vector2d> Undistort(const Eigen::Vector2d& xy_distorted) const;

  // Projects a point in the camera frame; nullopt when z <= 0. jacobian = d(uv)/d(p_cam).
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_cam,
                                         Eigen::Matrix<double, 2, 3>* jacobian = nullptr) const;
  // Ray through pixel uv with z = 1 (so depth * ray is the 3D point for a z-depth image).
  std::optional<Eigen::Vector3d> Unproject(const Eigen::Vector2d& uv) const;
  // Back-projects a pixel with z-depth in metres.
  std::optional<Eigen::Vector3d> Backproject(const Eigen::Vector2d& uv, double depth_m) const;

  // The same camera for an image scaled by `factor` (e.g. 0.5 for half resolution).
  Camera Scaled(double factor) const;
  Eigen::Matrix3d K() const;
};

}  // namespace semslam
