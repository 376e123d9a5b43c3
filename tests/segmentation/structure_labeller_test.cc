#include "semslam/segmentation/structure_labeller.h"

#include <iostream>

#include <gtest/gtest.h>

#include "room_fixture.h"

namespace semslam::segmentation {
namespace {

struct Scores {
  double accuracy = 0;
  double floor_recall = 0, wall_recall = 0, ceiling_recall = 0;
};

Scores Score(const LabelImage& truth, const LabelImage& got) {
  size_t total = 0, correct = 0, n[4] = {0, 0, 0, 0}, hit[4] = {0, 0, 0, 0};
  for (size_t i = 0; i < truth.num_pixels(); ++i) {
    const uint16_t t = truth.data()[i];
    ++total;
    correct += got.data()[i] == t;
    if (t <= 3) {
      ++n[t];
      hit[t] += got.data()[i] == t;
    }
  }
  Scores s;
  s.accuracy = double(correct) / total;
  s.floor_recall = n[1] ? double(hit[1]) / n[1] : 1;
  s.wall_recall = n[2] ? double(hit[2]) / n[2] : 1;
  s.ceiling_recall = n[3] ? double(hit[3]) / n[3] : 1;
  std::cout << "accuracy " << s.accuracy << " floor " << s.floor_recall << " wall " << s.wall_recall << " ceiling "
            << s.ceiling_recall << "\n";
  return s;
}

TEST(StructureLabeller, AnalyticRoomWithGravity) {
  const auto room = testing::RenderRoom({-0.8, 1.4, -1.6}, 30, -25, 4);
  auto result = LabelStructure(room.depth, room.camera, room.gravity_cam);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const Scores s = Score(room.labels, result->labels);
  EXPECT_GT(s.accuracy, 0.95);
  EXPECT_GT(s.floor_recall, 0.95);
  EXPECT_GT(s.wall_recall, 0.95);
  EXPECT_FALSE(result->up_estimated);
}

TEST(StructureLabeller, AnalyticRoomEstimatesGravityFromTheFloor) {
  const auto room = testing::RenderRoom({-0.8, 1.4, -1.6}, 30, -25, 4);
  auto result = LabelStructure(room.depth, room.camera, std::nullopt);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->up_estimated);
  const double angle = std::acos(std::clamp(result->up_cam.dot(-room.gravity_cam), -1.0, 1.0)) * 180 / M_PI;
  EXPECT_LT(angle, 2.0);
  const Scores s = Score(room.labels, result->labels);
  EXPECT_GT(s.accuracy, 0.95);
  EXPECT_GT(s.floor_recall, 0.95);
  EXPECT_GT(s.wall_recall, 0.95);
}

TEST(StructureLabeller, AnalyticRoomLookingUpFindsTheCeiling) {
  const auto room = testing::RenderRoom({0.5, 1.2, -1.0}, -40, 20, -3);
  auto result = LabelStructure(room.depth, room.camera, room.gravity_cam);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const Scores s = Score(room.labels, result->labels);
  EXPECT_GT(s.accuracy, 0.95);
  EXPECT_GT(s.ceiling_recall, 0.95);
  EXPECT_GT(s.wall_recall, 0.95);
}

TEST(StructureLabeller, TableTopIsNotFloorAndTableSidesAreNotWalls) {
  const auto room = testing::RenderRoom({-0.8, 1.4, -1.6}, 30, -25, 4);
  auto result = LabelStructure(room.depth, room.camera, room.gravity_cam);
  ASSERT_TRUE(result.ok());
  size_t table = 0, table_structure = 0;
  for (size_t i = 0; i < room.labels.num_pixels(); ++i)
    if (room.labels.data()[i] == indoor::kUnknown && room.depth.data()[i] > 0) {
      ++table;
      table_structure += result->labels.data()[i] != indoor::kUnknown;
    }
  ASSERT_GT(table, 500u);  // the table is in view
  EXPECT_LT(double(table_structure) / table, 0.1);
}

TEST(StructureLabeller, BadInput) {
  const auto room = testing::RenderRoom({-0.8, 1.4, -1.6}, 30, -25, 4);
  EXPECT_FALSE(LabelStructure(DepthImage(), room.camera, std::nullopt).ok());
  EXPECT_FALSE(LabelStructure(room.depth, room.camera, Eigen::Vector3d::Zero()).ok());
  StructureOptions bad;
  bad.grid_step_px = -1;
  EXPECT_FALSE(bad.Check().ok());
  EXPECT_FALSE(LabelStructure(room.depth, Camera::Pinhole(100, 100, 50, 50, 50, 50), std::nullopt).ok());
}

}  // namespace
}  // namespace semslam::segmentation
