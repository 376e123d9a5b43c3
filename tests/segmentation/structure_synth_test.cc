// Geometric labeller against the synthetic generator's exact labels (libs/synth indoor rooms
// with furniture, rendered by RunSynth and read back through libs/datasets), over several
// generator seeds, with and without the generator's depth-noise model, at two resolutions.
//
// Scoring (docs/tools/segment.md, "Structure accuracy"), over pixels with valid depth:
//   recall    = truth floor/wall pixels labelled with their own class / truth floor/wall pixels
//               (the "finds the floor and walls with > 95 % pixel accuracy")
//   precision = pixels labelled floor/wall/ceiling whose truth is that class / pixels so labelled,
//               where a pixel of another class labelled wall whose exact surface point lies within
//               3.5 cm of one of the room's wall planes is wall-compatible and left out of both
//               counts: pictures and shelf back panels 1.5-3 cm proud of the wall are inside the
//               depth noise and the inlier distance, no depth-only labeller can tell them from the
//               wall. Doors and windows (12 cm recessed in their reveals) count as errors. The wall
//               planes come from the generator's scene (the ceiling's extent: an axis-aligned box),
//               the exact surface points from a noise-free render of the same seed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "semslam/core/label_set.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/image_io.h"
#include "semslam/segmentation/structure_labeller.h"
#include "semslam/synth/synth.h"
#include "test_paths.h"

namespace semslam::segmentation {
namespace {

struct Score {
  size_t truth = 0, found = 0;  // floor + wall
  size_t wall_truth = 0, wall_found = 0;
  size_t labelled = 0, labelled_right = 0;
  void Add(const Score& s) {
    truth += s.truth;
    found += s.found;
    wall_truth += s.wall_truth;
    wall_found += s.wall_found;
    labelled += s.labelled;
    labelled_right += s.labelled_right;
  }
  double Recall() const { return double(found) / truth; }
  double WallRecall() const { return double(wall_found) / wall_truth; }
  double Precision() const { return double(labelled_right) / labelled; }
};

Eigen::Vector3d Backproject(const Camera& cam, int x, int y, double d) {
  return Eigen::Vector3d((x - cam.cx) / cam.fx * d, (y - cam.cy) / cam.fy * d, d);
}

// Renders `frames` frames 1 s apart (different views of the room) and scores every one.
Score ScoreSeed(const std::filesystem::path& scratch, uint64_t seed, bool depth_noise, int width, int height,
                int frames) {
  Score score;
  const std::string stem = "room_" + std::to_string(seed) + "_" + std::to_string(width);
  synth::SynthOptions o;
  o.out_dir = scratch / (stem + "_exact");
  o.frames = frames;
  o.camera_rate_hz = 1.0;
  o.width = width;
  o.height = height;
  o.seed = seed;
  o.progress = SilentProgress();
  auto setup = synth::PrepareSynth(o);
  EXPECT_TRUE(setup.ok()) << setup.status().ToString();
  if (!setup.ok()) return score;
  Eigen::AlignedBox3d room;
  for (const auto& obj : setup->scene.objects)
    if (obj.label == indoor::kCeiling) room = obj.bounds;
  EXPECT_FALSE(room.isEmpty());
  auto wall_distance = [&](const Eigen::Vector3d& p) {
    return std::min(std::min(std::abs(p.x() - room.min().x()), std::abs(p.x() - room.max().x())),
                    std::min(std::abs(p.y() - room.min().y()), std::abs(p.y() - room.max().y())));
  };
  auto summary = synth::RunSynth(o);
  EXPECT_TRUE(summary.ok()) << summary.status().ToString();
  const auto exact_dir = o.out_dir;
  auto dir = exact_dir;
  if (depth_noise) {
    dir = scratch / (stem + "_noise");
    o.out_dir = dir;
    o.depth_noise.enabled = true;
    summary = synth::RunSynth(o);
    EXPECT_TRUE(summary.ok()) << summary.status().ToString();
  }
  if (!summary.ok()) return score;
  auto source = datasets::OpenDataset(dir);
  auto exact = datasets::OpenDataset(exact_dir);
  EXPECT_TRUE(source.ok()) << source.status().ToString();
  EXPECT_TRUE(exact.ok()) << exact.status().ToString();
  if (!source.ok() || !exact.ok() || !(*source)->gravity_world()) return score;
  const Eigen::Vector3d g_world = (*source)->gravity_world()->normalized();
  for (size_t i = 0; i < (*source)->size(); ++i) {
    auto frame = (*source)->Read(i);
    auto exact_frame = (*exact)->Read(i);
    EXPECT_TRUE(frame.ok() && frame->gt_world_from_cam.has_value() && exact_frame.ok());
    if (!frame.ok() || !frame->gt_world_from_cam || !exact_frame.ok()) continue;
    auto truth = io::ReadLabelPng(dir / "labels" / (frame->name + ".png"));
    EXPECT_TRUE(truth.ok()) << truth.status().ToString();
    if (!truth.ok()) continue;
    const Eigen::Vector3d g_cam = frame->gt_world_from_cam->rotation.inverse() * g_world;
    auto result = LabelStructure(frame->depth, frame->camera, g_cam);
    EXPECT_TRUE(result.ok()) << result.status().ToString();
    if (!result.ok()) continue;
    const Camera& cam = frame->camera;
    size_t wall_truth_exact = 0, wall_truth_on_room_walls = 0;  // checks the room geometry used here
    for (size_t p = 0; p < truth->num_pixels(); ++p) {
      const int x = static_cast<int>(p % truth->width()), y = static_cast<int>(p / truth->width());
      const float de = exact_frame->depth.data()[p];
      const uint16_t t = truth->data()[p], l = result->labels.data()[p];
      if (t == indoor::kWall && de > 0) {
        ++wall_truth_exact;
        wall_truth_on_room_walls += wall_distance(*frame->gt_world_from_cam * Backproject(cam, x, y, de)) < 0.005;
      }
      if (!(frame->depth.data()[p] > 0)) continue;
      if (t == indoor::kFloor || t == indoor::kWall) {
        ++score.truth;
        score.found += l == t;
      }
      if (t == indoor::kWall) {
        ++score.wall_truth;
        score.wall_found += l == t;
      }
      if (l == indoor::kUnknown) continue;
      const bool structure = t == indoor::kFloor || t == indoor::kWall || t == indoor::kCeiling;
      if (l == indoor::kWall && !structure && de > 0 &&
          wall_distance(*frame->gt_world_from_cam * Backproject(cam, x, y, de)) < 0.035)
        continue;  // wall-compatible
      ++score.labelled;
      score.labelled_right += l == t;
    }
    // Most wall pixels lie on the four room planes (the rest: window and door reveals).
    EXPECT_GT(wall_truth_on_room_walls, 0.9 * wall_truth_exact) << "frame " << i;
  }
  return score;
}

void CheckSeeds(const std::vector<uint64_t>& seeds, bool depth_noise, int width, int height, int frames) {
  Score all;
  const auto scratch = semslam::testing::ScratchDir();
  for (uint64_t seed : seeds) {
    const Score s = ScoreSeed(scratch, seed, depth_noise, width, height, frames);
    ASSERT_GT(s.truth, 1000u);
    ASSERT_GT(s.labelled, 1000u);
    std::printf("seed %llu%s %dx%d: floor+wall recall %.4f (walls %.4f), precision %.4f\n",
                static_cast<unsigned long long>(seed), depth_noise ? " depth noise" : "", width, height, s.Recall(),
                s.WallRecall(), s.Precision());
    // Every seed, not only on average: the issue's > 95 %.
    EXPECT_GT(s.Recall(), 0.95) << "seed " << seed;
    EXPECT_GT(s.WallRecall(), 0.95) << "seed " << seed;
    // Sofa seats / bed tops in frames that show no floor are taken as floor, shelf backs flush with
    // the wall by more than 3.5 cm as wall (docs/tools/segment.md): worst seed measured 0.913.
    EXPECT_GT(s.Precision(), 0.88) << "seed " << seed;
    all.Add(s);
  }
  std::printf("all: floor+wall recall %.4f, precision %.4f\n", all.Recall(), all.Precision());
  EXPECT_GT(all.Recall(), 0.97);
  EXPECT_GT(all.Precision(), 0.95);
}

// Measured (6 frames 1 s apart, 320x240): recall 0.988-0.993 per seed, 0.991 over the five;
// precision 0.922-0.992, 0.978 (seed 1: a sofa seat taken as floor in views without floor).
TEST(StructureLabellerSynth, FloorAndWallsOfSyntheticRooms) { CheckSeeds({1, 2, 3, 4, 5}, false, 320, 240, 6); }

// Measured: recall 0.966-0.984 per seed, 0.978 over the five; precision 0.913-0.983, 0.968.
TEST(StructureLabellerSynth, FloorAndWallsWithDepthNoise) { CheckSeeds({1, 2, 3, 4, 5}, true, 320, 240, 6); }

// Full Kinect resolution: the normal window follows the image size (auto grid step). Measured:
// recall 0.984 / 0.986, precision 0.985 / 0.975.
TEST(StructureLabellerSynth, FloorAndWallsWithDepthNoiseAt640x480) { CheckSeeds({6, 11}, true, 640, 480, 4); }

}  // namespace
}  // namespace semslam::segmentation
