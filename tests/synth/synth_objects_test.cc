// The generator's object ground truth (docs/synth.md "Object ground truth"): every object's
// oriented box is the tight box of all its parts in its own yaw frame, gt_objects.json and
// gt_tracks.txt hold those boxes, and a frame's tracks are the objects with enough pixels in
// instances/.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "semslam/io/image_io.h"
#include "semslam/io/object_map_io.h"
#include "semslam/synth/synth.h"
#include "test_paths.h"

namespace semslam::synth {
namespace {

namespace fs = std::filesystem;

SynthOptions ObjectsTestOptions(const fs::path& out) {
  SynthOptions o;
  o.out_dir = out;
  o.frames = 4;
  o.width = 80;
  o.height = 60;
  o.seed = 5;
  return o;
}

bool ObjectsTestIsStructure(const std::string& cls) {
  return cls == "floor" || cls == "wall" || cls == "ceiling" || cls == "window" || cls == "door" || cls == "picture";
}

TEST(SynthObjects, BoxesAreTightInTheObjectsYawFrame) {
  auto setup = PrepareSynth(ObjectsTestOptions(testing::ScratchDir() / "unused"));
  ASSERT_TRUE(setup.ok()) << setup.status().ToString();
  const Scene& scene = setup->scene;
  std::vector<Eigen::Vector3d> lo(scene.objects.size(), Eigen::Vector3d::Constant(1e9));
  std::vector<Eigen::Vector3d> hi(scene.objects.size(), Eigen::Vector3d::Constant(-1e9));
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    const uint32_t inst = scene.face_instances[f];
    const OrientedBox3& b = scene.objects[inst - 1].box;
    const Eigen::Matrix3d box_from_world = Eigen::AngleAxisd(-b.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (uint32_t v : scene.faces[f]) {
      const Eigen::Vector3d local = box_from_world * (scene.vertices[v] - b.center);
      lo[inst - 1] = lo[inst - 1].cwiseMin(local);
      hi[inst - 1] = hi[inst - 1].cwiseMax(local);
    }
  }
  int rotated = 0;
  for (size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& o = scene.objects[k];
    if (lo[k].x() > 1e8) continue;  // no faces
    EXPECT_DOUBLE_EQ(o.box.yaw, o.yaw);
    // Every vertex inside, and the box touches the extreme vertices on all six sides.
    EXPECT_LT((lo[k] + 0.5 * o.box.size).cwiseAbs().maxCoeff(), 1e-9) << o.name;
    EXPECT_LT((hi[k] - 0.5 * o.box.size).cwiseAbs().maxCoeff(), 1e-9) << o.name;
    const double aabb = o.bounds.volume();
    EXPECT_LE(o.box.Volume(), aabb * (1 + 1e-9) + 1e-12) << o.name;
    const double r = std::remainder(o.yaw, M_PI / 2);
    if (o.name == "chair" && std::abs(r) > 0.01) {
      ++rotated;
      EXPECT_LT(o.box.Volume(), aabb) << "a chair's yaw frame box is tighter than its world AABB";
    }
  }
  EXPECT_GT(rotated, 0) << "seed 5 places chairs with a yaw off the axes";
}

TEST(SynthObjects, GroundTruthFilesFollowTheInstances) {
  const fs::path dir = testing::ScratchDir() / "seq";
  const SynthOptions o = ObjectsTestOptions(dir);
  ASSERT_TRUE(RunSynth(o).ok());
  auto setup = PrepareSynth(o);
  ASSERT_TRUE(setup.ok());
  auto gt = io::ReadObjectMapJson(dir / "gt_objects.json");
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  auto tracks = io::ReadTracksTxt(dir / "gt_tracks.txt");
  ASSERT_TRUE(tracks.ok()) << tracks.status().ToString();
  ASSERT_FALSE(gt->objects.empty());
  std::map<int64_t, io::MapObjectRecord> by_id;
  for (const io::MapObjectRecord& r : gt->objects) {
    EXPECT_FALSE(ObjectsTestIsStructure(r.class_name)) << r.class_name;
    const SceneObject& so = setup->scene.objects.at(static_cast<size_t>(r.id - 1));
    EXPECT_EQ(r.class_id, so.label);
    EXPECT_LT((r.box.center - so.box.center).norm(), 1e-9);
    EXPECT_DOUBLE_EQ(r.box.yaw, so.box.yaw);
    by_id[r.id] = r;
  }
  // 200 px at 640 x 480 scaled to 80 x 60: 3 px.
  const int64_t min_pixels = 3;
  std::map<double, std::set<int64_t>> expected, written;
  for (const int64_t t : setup->frame_stamps_ns) {
    auto inst = io::ReadLabelPng(dir / "instances" / (StampName(t) + ".png"));
    ASSERT_TRUE(inst.ok());
    std::map<int64_t, int64_t> count;
    for (const uint16_t v : inst->buffer()) ++count[v];
    for (const auto& [id, n] : count) {
      if (id == 0 || n < min_pixels) continue;
      const SceneObject& so = setup->scene.objects.at(static_cast<size_t>(id - 1));
      const std::string cls = IndoorLabelSet().FindById(so.label)->name;
      if (!ObjectsTestIsStructure(cls)) expected[std::round(t * 1e-3) * 1e-6].insert(id);
    }
  }
  for (const io::TrackedBox& b : *tracks) {
    written[std::round(b.stamp_s * 1e6) * 1e-6].insert(b.track_id);
    ASSERT_TRUE(by_id.count(b.track_id)) << b.track_id;
    EXPECT_LT((b.box.center - by_id[b.track_id].box.center).norm(), 1e-4);  // tracks.txt: 5 decimals
    EXPECT_EQ(b.class_name, by_id[b.track_id].class_name);
  }
  EXPECT_EQ(written, expected);
}

TEST(SynthObjects, MovingObjectsMoveAndTheirTracksFollow) {
  const fs::path dir = testing::ScratchDir() / "seq";
  SynthOptions o = ObjectsTestOptions(dir);
  // Seed 1, 300 frames at 40 x 30: the walking box is in view in 34 frames, the pushed chair in 16.
  o.frames = 300;
  o.width = 40;
  o.height = 30;
  o.seed = 1;
  o.dynamic_objects = 2;
  ASSERT_TRUE(RunSynth(o).ok());
  auto setup = PrepareSynth(o);
  ASSERT_TRUE(setup.ok());
  ASSERT_EQ(setup->moving.size(), 2u);
  auto tracks = io::ReadTracksTxt(dir / "gt_tracks.txt");
  ASSERT_TRUE(tracks.ok()) << tracks.status().ToString();
  std::map<uint32_t, const MovingObject*> movers;
  for (const MovingObject& m : setup->moving) movers[m.instance] = &m;
  const Camera& cam = setup->camera;
  std::map<uint32_t, std::vector<Eigen::Vector3d>> seen_centres;  // box centres of frames with pixels
  for (const int64_t t : setup->frame_stamps_ns) {
    const std::string name = StampName(t) + ".png";
    auto inst = io::ReadLabelPng(dir / "instances" / name);
    auto depth = io::ReadRawDepthPng(dir / "depth" / name);
    ASSERT_TRUE(inst.ok() && depth.ok());
    const Rigid3d world_from_cam = setup->WorldFromCam(t);
    const double u = setup->SequenceFraction(t);
    for (const auto& [id, m] : movers) {
      const OrientedBox3 box = m->BoxAt(u);
      const Eigen::Matrix3d box_from_world = Eigen::AngleAxisd(-box.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      int pixels = 0;
      for (int y = 0; y < inst->height(); ++y)
        for (int x = 0; x < inst->width(); ++x) {
          if (inst->at(x, y) != id) continue;
          const double z = depth->at(x, y) / 5000.0;
          ASSERT_GT(z, 0);
          const Eigen::Vector3d p = world_from_cam * Eigen::Vector3d((x - cam.cx) / cam.fx * z, (y - cam.cy) / cam.fy * z, z);
          const Eigen::Vector3d local = box_from_world * (p - box.center);
          // On the object at its pose of this frame (depth quantized to 0.2 mm).
          EXPECT_LE((local.cwiseAbs() - 0.5 * box.size).maxCoeff(), 2e-3) << m->local.faces.size();
          ++pixels;
        }
      // No moving object ever covers more than half of the view (the path rule), so the static
      // scene stays in sight beside it.
      EXPECT_LE(pixels, inst->width() * inst->height() / 2) << "instance " << id << " at " << name;
      if (pixels > 0) seen_centres[id].push_back(box.center);
    }
  }
  ASSERT_GE(seen_centres[setup->moving[0].instance].size(), 2u) << "the walking box is in view in two frames";
  ASSERT_GE(seen_centres[setup->moving[1].instance].size(), 2u) << "the pushed chair is in view in two frames";
  for (const auto& [id, centres] : seen_centres)
    if (centres.size() > 1) {
      // The walking box returns to its start at the last frame: the farthest pair of its poses.
      double moved = 0;
      for (const Eigen::Vector3d& a : centres)
        for (const Eigen::Vector3d& c : centres) moved = std::max(moved, (a - c).norm());
      EXPECT_GT(moved, 0.05) << "instance " << id;
    }
  // gt_tracks.txt follows the moving boxes frame by frame.
  int moving_lines = 0;
  for (const io::TrackedBox& b : *tracks) {
    const auto it = movers.find(static_cast<uint32_t>(b.track_id));
    if (it == movers.end()) continue;
    const int64_t t_ns = std::llround(b.stamp_s * 1e6) * 1000;
    EXPECT_LT((b.box.center - it->second->BoxAt(setup->SequenceFraction(t_ns)).center).norm(), 1e-4);
    ++moving_lines;
  }
  EXPECT_GT(moving_lines, 0);
  auto gt = io::ReadObjectMapJson(dir / "gt_objects.json");
  ASSERT_TRUE(gt.ok());
  for (const io::MapObjectRecord& r : gt->objects) EXPECT_EQ(r.dynamic, movers.count(static_cast<uint32_t>(r.id)) > 0);
}

}  // namespace
}  // namespace semslam::synth
