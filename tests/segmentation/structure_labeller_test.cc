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

// A window set 12 cm into the far wall (z = 2.5 -> 2.62 over x in [-0.7, 0.7], y in [0.9, 2.1]):
// its pane is a vertical plane parallel to the wall and behind it, i.e. a recess, not a wall.
// Reveal faces are not rendered; the pane is re-intersected exactly, so the expectation is purely
// geometric.
TEST(StructureLabeller, WindowRecessedInTheWallIsNotWall) {
  const Eigen::Vector3d position(0.1, 1.5, -0.5);
  auto room = testing::RenderRoom(position, 5, -10, 0, 0.0);
  size_t window = 0;
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) {
      const double z = room.depth.at(u, v);
      const Eigen::Vector3d ray = room.world_from_cam * Eigen::Vector3d((u - 159.5) / 260, (v - 119.5) / 260, 1.0);
      const Eigen::Vector3d hit = position + z * ray;
      if (room.labels.at(u, v) != indoor::kWall || std::abs(hit.z() - 2.5) > 1e-6) continue;
      const double t = (2.62 - position.z()) / ray.z();
      const Eigen::Vector3d pane = position + t * ray;
      if (std::abs(pane.x()) < 0.7 && pane.y() > 0.9 && pane.y() < 2.1) {
        room.depth.at(u, v) = static_cast<float>(t);
        room.labels.at(u, v) = indoor::kWindow;
        ++window;
      }
    }
  ASSERT_GT(window, 4000u);  // the window fills a good part of the view
  auto result = LabelStructure(room.depth, room.camera, room.gravity_cam);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  size_t window_as_wall = 0, wall = 0, wall_found = 0;
  for (size_t i = 0; i < room.labels.num_pixels(); ++i) {
    const uint16_t t = room.labels.data()[i], l = result->labels.data()[i];
    window_as_wall += t == indoor::kWindow && l == indoor::kWall;
    wall += t == indoor::kWall;
    wall_found += t == indoor::kWall && l == indoor::kWall;
  }
  std::cout << "window pixels labelled wall " << window_as_wall << " / " << window << ", wall recall "
            << double(wall_found) / wall << "\n";
  EXPECT_LT(double(window_as_wall) / window, 0.05);
  EXPECT_GT(double(wall_found) / wall, 0.95);
}

TEST(StructureLabeller, BadInput) {
  const auto room = testing::RenderRoom({-0.8, 1.4, -1.6}, 30, -25, 4);
  EXPECT_FALSE(LabelStructure(DepthImage(), room.camera, std::nullopt).ok());
  EXPECT_FALSE(LabelStructure(room.depth, room.camera, Eigen::Vector3d::Zero()).ok());
  StructureOptions bad;
  bad.grid_step_px = -1;
  EXPECT_FALSE(bad.Check().ok());
  StructureOptions bad_fraction;
  bad_fraction.on_plane_fraction = 1.5;
  EXPECT_FALSE(bad_fraction.Check().ok());
  StructureOptions bad_floor;
  bad_floor.min_floor_fraction = 0;
  EXPECT_FALSE(bad_floor.Check().ok());
  EXPECT_FALSE(LabelStructure(room.depth, Camera::Pinhole(100, 100, 50, 50, 50, 50), std::nullopt).ok());
}

}  // namespace
}  // namespace semslam::segmentation
