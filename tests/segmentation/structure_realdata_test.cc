// Geometric labeller on real 7-Scenes RedKitchen frames (raw Kinect depth, mm): without a
// gravity prior it must find the floor below everything else and vertical walls, judged
// against the dataset's own gravity file (gravity-direction.txt is in the world frame of the
// poses: g_cam = R_world_from_cam^T g_world).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <gtest/gtest.h>

#include "semslam/core/label_set.h"
#include "semslam/io/image_io.h"
#include "semslam/segmentation/structure_labeller.h"
#include "test_paths.h"

namespace semslam::segmentation {
namespace {

const std::filesystem::path kScene = semslam::testing::SharedDataDir() / "7scenes_redkitchen";

class SevenScenesFrame : public ::testing::TestWithParam<int> {};

TEST_P(SevenScenesFrame, FloorBelowWallsVertical) {
  SEMSLAM_REQUIRE_PATH(kScene / "gravity-direction.txt");
  char name[32];
  std::snprintf(name, sizeof(name), "frame-%06d", GetParam());
  auto depth = io::ReadDepthPng(kScene / (std::string(name) + ".depth.png"), 1000.0);
  ASSERT_TRUE(depth.ok()) << depth.status().ToString();
  Eigen::Vector3d g_world;
  std::ifstream(kScene / "gravity-direction.txt") >> g_world[0] >> g_world[1] >> g_world[2];
  Eigen::Matrix4d world_from_cam;
  std::ifstream pose(kScene / (std::string(name) + ".pose.txt"));
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) pose >> world_from_cam(r, c);
  const Eigen::Vector3d up = -(world_from_cam.block<3, 3>(0, 0).transpose() * g_world).normalized();
  const Camera camera = Camera::Pinhole(640, 480, 585, 585, 320, 240);

  auto result = LabelStructure(*depth, camera, std::nullopt);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_LT(std::acos(std::clamp(result->up_cam.dot(up), -1.0, 1.0)) * 180 / M_PI, 5.0);

  // Heights along the dataset's gravity of every valid pixel, and of the floor pixels.
  std::vector<double> all, floor;
  size_t walls = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const float d = depth->at(x, y);
      if (!(d > 0)) continue;
      const double h = Eigen::Vector3d((x - 320.0) / 585 * d, (y - 240.0) / 585 * d, d).dot(up);
      all.push_back(h);
      if (result->labels.at(x, y) == indoor::kFloor) floor.push_back(h);
      walls += result->labels.at(x, y) == indoor::kWall;
    }
  std::cout << name << ": floor " << floor.size() << ", wall " << walls << " of " << all.size() << " valid pixels\n";
  ASSERT_GT(floor.size(), all.size() / 10);  // the floor is well in view in these frames
  ASSERT_GT(walls, all.size() / 20);         // so are the cabinet fronts / walls
  std::sort(all.begin(), all.end());
  std::sort(floor.begin(), floor.end());
  const double floor_h = floor[floor.size() / 2];
  size_t below = 0;
  for (double h : all) below += h < floor_h - 0.10;
  EXPECT_LT(double(below) / all.size(), 0.03) << "floor is not the lowest surface";
  EXPECT_GT(all[all.size() / 2] - floor_h, 0.3) << "most of the scene should be well above the floor";
  for (const StructurePlane& plane : result->planes) {
    const double c = std::abs(plane.normal.dot(up));
    if (plane.label == indoor::kFloor) {
      EXPECT_GT(c, std::cos(5 * M_PI / 180));
    } else if (plane.label == indoor::kWall) {
      EXPECT_LT(c, std::sin(5 * M_PI / 180));
    }
  }

  // With the dataset's gravity as the prior the labels barely change.
  auto with_gravity = LabelStructure(*depth, camera, Eigen::Vector3d(-up));
  ASSERT_TRUE(with_gravity.ok());
  size_t same = 0;
  for (size_t i = 0; i < result->labels.num_pixels(); ++i) same += result->labels.data()[i] == with_gravity->labels.data()[i];
  EXPECT_GT(double(same) / result->labels.num_pixels(), 0.9);
}

// Frames with the floor in view (checked by looking at the colour images).
INSTANTIATE_TEST_SUITE_P(RedKitchen, SevenScenesFrame, ::testing::Values(0, 50, 100, 125));

}  // namespace
}  // namespace semslam::segmentation
