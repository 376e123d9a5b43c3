// Camera models: Jacobians vs central differences, Distort/Undistort inverse, project/unproject.
#include "semslam/core/camera.h"

#include <random>

#include <gtest/gtest.h>

namespace semslam {
namespace {

std::vector<Camera> Cameras() {
  Camera pin = Camera::Pinhole(640, 480, 525.0, 520.0, 319.5, 239.5);
  Camera rad = Camera::Pinhole(752, 480, 458.654, 457.296, 367.215, 248.375);
  rad.model = CameraModel::kRadTan;
  rad.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};  // EuRoC cam0
  Camera equi = Camera::Pinhole(512, 512, 190.97, 190.97, 254.93, 256.89);
  equi.model = CameraModel::kEquidistant;
  equi.distortion = {0.0034823894, 0.0007150348, -0.0020532361, 0.0002029367};  // TUM-VI cam0
  Camera rad5 = Camera::Pinhole(640, 480, 517.3, 516.5, 318.6, 255.3);
  rad5.model = CameraModel::kRadTan;
  rad5.distortion = {0.262383, -0.953104, -0.005358, 0.002628, 1.163314};  // TUM freiburg1, with k3
  return {pin, rad, equi, rad5};
}

TEST(Camera, ProjectJacobianMatchesNumeric) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-0.5, 0.5), z(0.5, 5.0);
  for (const Camera& cam : Cameras()) {
    SCOPED_TRACE(CameraModelName(cam.model));
    for (int i = 0; i < 200; ++i) {
      const double depth = z(gen);
      const Eigen::Vector3d p(u(gen) * depth, u(gen) * depth, depth);
      Eigen::Matrix<double, 2, 3> J;
      const auto uv = cam.Project(p, &J);
      ASSERT_TRUE(uv.has_value());
      Eigen::Matrix<double, 2, 3> numeric;
      const double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d d = Eigen::Vector3d::Unit(k) * h;
        numeric.col(k) = (*cam.Project(p + d) - *cam.Project(p - d)) / (2 * h);
      }
      EXPECT_LT((J - numeric).cwiseAbs().maxCoeff(), 1e-5 * (1 + J.cwiseAbs().maxCoeff())) << p.transpose();
      // Distortion Jacobian on its own.
      const Eigen::Vector2d xy(p.x() / p.z(), p.y() / p.z());
      Eigen::Matrix2d Jd;
      cam.Distort(xy, &Jd);
      Eigen::Matrix2d nd;
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector2d d = Eigen::Vector2d::Unit(k) * 1e-7;
        nd.col(k) = (cam.Distort(xy + d) - cam.Distort(xy - d)) / 2e-7;
      }
      EXPECT_LT((Jd - nd).cwiseAbs().maxCoeff(), 1e-7);
    }
  }
}

TEST(Camera, UndistortInvertsDistortAndUnprojectInvertsProject) {
  std::mt19937 gen(12);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (const Camera& cam : Cameras()) {
    SCOPED_TRACE(CameraModelName(cam.model));
    for (int i = 0; i < 300; ++i) {
      const Eigen::Vector2d xy(u(gen), u(gen));
      const auto back = cam.Undistort(cam.Distort(xy));
      ASSERT_TRUE(back.has_value()) << xy.transpose();
      EXPECT_LT((*back - xy).norm(), 1e-10) << xy.transpose();
      const Eigen::Vector3d p(xy.x() * 2.0, xy.y() * 2.0, 2.0);
      const auto uv = cam.Project(p);
      ASSERT_TRUE(uv.has_value());
      const auto ray = cam.Unproject(*uv);
      ASSERT_TRUE(ray.has_value());
      EXPECT_DOUBLE_EQ(ray->z(), 1.0);
      EXPECT_LT((*ray * 2.0 - p).norm(), 1e-9);
      const auto bp = cam.Backproject(*uv, 2.0);
      ASSERT_TRUE(bp.has_value());
      EXPECT_LT((*bp - p).norm(), 1e-9);
    }
  }
}

TEST(Camera, PinholeAnalyticAndEdgeCases) {
  const Camera cam = Camera::Pinhole(640, 480, 500, 400, 320, 240);
  EXPECT_TRUE(cam.Check().ok());
  EXPECT_FALSE(cam.HasDistortion());
  const auto uv = cam.Project(Eigen::Vector3d(1, -2, 4));
  ASSERT_TRUE(uv);
  EXPECT_DOUBLE_EQ(uv->x(), 320 + 500 * 0.25);
  EXPECT_DOUBLE_EQ(uv->y(), 240 - 400 * 0.5);
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(0, 0, 0)));
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(0, 0, -1)));
  Camera bad = cam;
  bad.fx = 0;
  EXPECT_FALSE(bad.Check().ok());
  bad = cam;
  bad.width = 0;
  EXPECT_FALSE(bad.Check().ok());
  // Half resolution: pixel centres scale as (u + 0.5) * f - 0.5.
  const Camera half = cam.Scaled(0.5);
  EXPECT_EQ(half.width, 320);
  EXPECT_DOUBLE_EQ(half.fx, 250);
  EXPECT_DOUBLE_EQ(half.cx, (320 + 0.5) * 0.5 - 0.5);
  const Eigen::Matrix3d K = cam.K();
  EXPECT_EQ(K(0, 2), 320);
  EXPECT_EQ(K(2, 2), 1);
}

// radtan's fifth coefficient is OpenCV's k3 (r^6), and only radtan has one.
TEST(Camera, RadTanK3IsTheSixthPowerTerm) {
  Camera c = Camera::Pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
  c.model = CameraModel::kRadTan;
  c.distortion = {0, 0, 0, 0, 2.0};
  EXPECT_TRUE(c.HasDistortion());
  const Eigen::Vector2d xy(0.3, -0.4);  // r^2 = 0.25
  const Eigen::Vector2d d = c.Distort(xy);
  EXPECT_NEAR(d.x(), 0.3 * (1.0 + 2.0 * 0.25 * 0.25 * 0.25), 1e-15);
  EXPECT_NEAR(d.y(), -0.4 * (1.0 + 2.0 * 0.25 * 0.25 * 0.25), 1e-15);
  EXPECT_TRUE(c.Check().ok());
  c.model = CameraModel::kEquidistant;
  EXPECT_FALSE(c.Check().ok());
}

TEST(Camera, ModelNames) {
  for (auto m : {CameraModel::kPinhole, CameraModel::kRadTan, CameraModel::kEquidistant}) {
    auto parsed = ParseCameraModel(CameraModelName(m));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, m);
  }
  EXPECT_EQ(*ParseCameraModel("radial-tangential"), CameraModel::kRadTan);
  EXPECT_FALSE(ParseCameraModel("omni").ok());
}

}  // namespace
}  // namespace semslam
