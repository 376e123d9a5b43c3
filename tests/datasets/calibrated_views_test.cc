// The calibrated-view readers (Middlebury multi-view <set>_par.txt, Strecha <image>.camera) on tiny
// generated sets: poses against the projection each format defines, detection, and the errors
// (naming file:line) for malformed files.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "semslam/datasets/frame_source.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;

void CalibViewsWriteText(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

void CalibViewsWriteImage(const fs::path& p) {
  cv::Mat m(6, 8, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(cv::imwrite(p.string(), m));
}

// Rotation about z by 90 deg (row-major), a proper rotation.
constexpr const char* kCalibViewsRz = "0 -1 0 1 0 0 0 0 1";

// Projection of a world point with world_from_cam and the camera (x right, y down, z forward).
Eigen::Vector2d CalibViewsProject(const Camera& c, const Rigid3d& world_from_cam, const Eigen::Vector3d& x) {
  const Eigen::Vector3d p = world_from_cam.rotation.inverse() * (x - world_from_cam.translation);
  return {c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy};
}

fs::path MiddleburySet(const std::string& body) {
  const fs::path d = testing::ScratchDir() / "mview";
  fs::create_directories(d);
  for (const char* n : {"v01.png", "v02.png"}) CalibViewsWriteImage(d / n);
  CalibViewsWriteText(d / "toy_par.txt", body);
  return d;
}

const std::string kCalibViewsK = "100 0 4 0 110 3 0 0 1";

TEST(MiddleburyMview, PosesFollowKRtAndTheSetIsDetected) {
  const fs::path d = MiddleburySet("2\nv01.png " + kCalibViewsK + " 1 0 0 0 1 0 0 0 1 0 0 2\nv02.png " +
                                   kCalibViewsK + " " + kCalibViewsRz + " 0.5 0 2\n");
  auto src = datasets::OpenDataset(d);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  EXPECT_EQ(s.layout(), "middlebury_mview");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_FALSE(s.has_depth());
  EXPECT_EQ(s.frame_name(1), "v02");
  EXPECT_DOUBLE_EQ(s.camera().fx, 100.0);
  EXPECT_DOUBLE_EQ(s.camera().cy, 3.0);
  EXPECT_EQ(s.camera().width, 8);
  ASSERT_TRUE(s.ground_truth().has_value());
  const Eigen::Vector3d x(0.3, -0.2, 1.5);
  const Eigen::Matrix3d r = (Eigen::Matrix3d() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished();
  const Eigen::Vector3d pc = r * x + Eigen::Vector3d(0.5, 0, 2);  // x ~ K (R X + t)
  const Eigen::Vector2d want(100 * pc.x() / pc.z() + 4, 110 * pc.y() / pc.z() + 3);
  const auto pose = s.ground_truth()->Interpolate(s.stamp(1));
  ASSERT_TRUE(pose.has_value());
  EXPECT_LT((CalibViewsProject(s.camera(), *pose, x) - want).norm(), 1e-9);
  auto f = s.Read(0);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->color.width(), 8);
}

TEST(MiddleburyMview, MalformedParFilesNameTheFileAndLine) {
  const auto expect_error = [](const std::string& body, const std::string& what) {
    const fs::path d = MiddleburySet(body);
    auto src = datasets::OpenDataset(d);
    ASSERT_FALSE(src.ok()) << body;
    EXPECT_NE(src.status().message().find("toy_par.txt:" + what), std::string::npos) << src.status().message();
  };
  const std::string good = "v01.png " + kCalibViewsK + " 1 0 0 0 1 0 0 0 1 0 0 2\n";
  expect_error("3\n" + good + good, "3: announces 3 images, holds 2");
  expect_error("1\n" + good + good, "3: more image lines");
  expect_error("x\n" + good, "1: expected the number of images");
  expect_error("1\nv01.png 100 0 4\n", "2: expected 'name");
  expect_error("1\nv01.png " + kCalibViewsK + " 1 0 0 0 1 0 0 0 1 0 0 nan\n", "2: expected a finite number");
  expect_error("1\nv01.png " + kCalibViewsK + " 2 0 0 0 1 0 0 0 1 0 0 2\n", "2: rotation");
  expect_error("2\n" + good + "v02.png 90 0 4 0 110 3 0 0 1 1 0 0 0 1 0 0 0 1 0 0 2\n", "3: intrinsics differ");
  expect_error("1\n../v01.png " + kCalibViewsK + " 1 0 0 0 1 0 0 0 1 0 0 2\n", "2: image name");
}

fs::path StrechaSet(const std::string& second_camera) {
  const fs::path d = testing::ScratchDir() / "strecha";
  fs::create_directories(d / "images");
  fs::create_directories(d / "gt_dense_cameras");
  for (const char* n : {"0000.jpg", "0001.jpg"}) CalibViewsWriteImage(d / "images" / n);
  CalibViewsWriteText(d / "gt_dense_cameras" / "0000.jpg.camera",
                      "100 0 4\n0 110 3\n0 0 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 -2\n8 6\n");
  CalibViewsWriteText(d / "gt_dense_cameras" / "0001.jpg.camera", second_camera);
  return d;
}

TEST(Strecha, PosesAreCameraToWorldRotationAndCentre) {
  const fs::path d = StrechaSet("100 0 4\n0 110 3\n0 0 1\n0 0 0\n0 -1 0\n1 0 0\n0 0 1\n1 2 -3\n8 6\n");
  auto src = datasets::OpenDataset(d);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  EXPECT_EQ(s.layout(), "strecha");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.frame_name(0), "0000");
  EXPECT_FALSE(s.has_depth());
  const Eigen::Matrix3d r = (Eigen::Matrix3d() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished();
  const Eigen::Vector3d c(1, 2, -3), x(0.4, 1.1, 2.0);
  const Eigen::Vector3d pc = r.transpose() * (x - c);  // x ~ K R^T (X - C)
  const Eigen::Vector2d want(100 * pc.x() / pc.z() + 4, 110 * pc.y() / pc.z() + 3);
  const auto pose = s.ground_truth()->Interpolate(s.stamp(1));
  ASSERT_TRUE(pose.has_value());
  EXPECT_LT((CalibViewsProject(s.camera(), *pose, x) - want).norm(), 1e-9);
  ASSERT_TRUE(s.Read(1).ok());
}

TEST(Strecha, MalformedCameraFilesNameTheFileAndLine) {
  const auto expect_error = [](const std::string& cam, const std::string& what) {
    const fs::path d = StrechaSet(cam);
    auto src = datasets::OpenDataset(d);
    ASSERT_FALSE(src.ok()) << cam;
    EXPECT_NE(src.status().message().find("0001.jpg.camera:" + what), std::string::npos) << src.status().message();
  };
  expect_error("100 0 4\n0 110 3\n0 0 1\n0.1 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 0\n8 6\n", "4: non-zero distortion");
  expect_error("100 0 4\n0 110 3\n0 0 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 0\n", "8: expected 9 lines");
  expect_error("100 0 4\n0 110 3\n0 0 1\n0 0 0\n1 0 0\n0 1 0\n0 0 -1\n0 0 0\n8 6\n", "5: ");
  expect_error("100 0 4\n0 110 3\n0 0 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 0\n8 -6\n", "9: expected the image width");
  expect_error("100 0 4\n0 110 3\n0 0 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 0\n9 6\n", "1: intrinsics or size differ");
  expect_error("100 0 4\n0 110 x\n0 0 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 0\n8 6\n", "2: expected a finite number");
}

}  // namespace
}  // namespace semslam
