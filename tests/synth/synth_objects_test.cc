// The generator's object ground truth (docs/synth.md "Object ground truth"): every object's
// oriented box is the tight box of all its parts in its own yaw frame, gt_objects.json and
// gt_tracks.txt hold those boxes, and a frame's tracks are the objects with enough pixels in
// instances/.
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

}  // namespace
}  // namespace semslam::synth
