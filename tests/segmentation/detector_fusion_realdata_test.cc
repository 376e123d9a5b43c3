// The acceptance path of docs/tools/segment.md "Detection models": `segment` with a detector on
// 7-Scenes frames writes labels/ that `fuse_tsdf --labels` fuses into a labelled mesh.
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/label_set.h"
#include "semslam/io/ply.h"
#include "semslam/io/segmentation_folder.h"
#include "test_paths.h"

namespace {

namespace fs = std::filesystem;
using semslam::testing::BinDir;
using semslam::testing::RunCommand;
using semslam::testing::ScratchDir;
using semslam::testing::SharedDataDir;
using semslam::testing::SharedModelsDir;
using semslam::testing::SourceDir;

TEST(DetectorFusion, SegmentWithYoloxThenFuseTsdfLabelsGivesALabelledMesh) {
  const fs::path scene = SharedDataDir() / "7scenes_redkitchen";
  SEMSLAM_REQUIRE_PATH(scene / "frame-000000.depth.png");
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "yolox_nano" / "yolox_nano.onnx");
  const fs::path dir = ScratchDir();
  std::string out;
  // As docs/tools/segment.md shows it.
  ASSERT_EQ(RunCommand((BinDir() / "segment").string() + " --dataset " + scene.string() + " --model " +
                           (SourceDir() / "configs" / "models" / "yolox_nano.yaml").string() + " --models_root " +
                           SharedModelsDir().string() + " --indoor --overlay --stride 100 --max_frames 4 --out " +
                           (dir / "seg").string() + " --quiet --threads 2",
                       &out),
            0)
      << out;
  auto seg = semslam::io::SegmentationFolderReader::Open(dir / "seg");
  ASSERT_TRUE(seg.ok()) << seg.status().ToString();
  EXPECT_EQ(seg->manifest().task, "detection");
  EXPECT_TRUE(seg->manifest().labels);
  EXPECT_TRUE(seg->manifest().indoor_ids);
  EXPECT_TRUE(seg->manifest().instances);
  auto set = seg->ReadLabelSet();
  ASSERT_TRUE(set.ok()) << set.status().ToString();
  EXPECT_EQ(set->size(), semslam::IndoorLabelSet().size());
  auto dets = seg->ReadDetections();
  ASSERT_TRUE(dets.ok()) << dets.status().ToString();
  ASSERT_EQ(dets->frames.size(), 4u);
  // Every confident detection's instance pixels carry its indoor class and its score.
  size_t checked = 0;
  std::set<uint16_t> classes;
  for (const auto& f : dets->frames) {
    EXPECT_TRUE(fs::exists(dir / "seg" / "overlay" / (f.name + ".jpg"))) << f.name;
    auto labels = seg->ReadLabels(f.name, 640, 480);
    ASSERT_TRUE(labels.ok()) << labels.status().ToString();
    auto conf = seg->ReadConfidence(f.name, 640, 480);
    ASSERT_TRUE(conf.ok()) << conf.status().ToString();
    auto inst = seg->ReadInstances(f.name, 640, 480);
    ASSERT_TRUE(inst.ok()) << inst.status().ToString();
    for (size_t i = 0; i < labels->num_pixels(); ++i) classes.insert(labels->data()[i]);
    for (const auto& d : f.detections) {
      if (d.score < 0.5) continue;
      for (size_t i = 0; i < inst->num_pixels(); ++i) {
        if (inst->data()[i] != d.instance) continue;
        ASSERT_EQ(labels->data()[i], d.indoor_id.value()) << f.name << " " << d.class_name;
        ASSERT_NEAR(conf->data()[i], d.score, 1e-4) << f.name;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0u) << "no confident detection with an instance mask in 4 frames";
  EXPECT_TRUE(classes.count(semslam::indoor::kFloor));  // structure classes where no detection covers
  EXPECT_TRUE(classes.count(semslam::indoor::kWall));

  ASSERT_EQ(RunCommand((BinDir() / "fuse_tsdf").string() + " --dataset " + scene.string() + " --labels " +
                           (dir / "seg").string() + " --stride 100 --max_frames 4 --voxel_size_m 0.03 --out " +
                           (dir / "fused").string() + " --quiet",
                       &out),
            0)
      << out;
  auto mesh = semslam::io::ReadPly(dir / "fused" / "mesh.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_TRUE(mesh->has_labels());
  size_t labelled = 0, objects = 0;
  for (uint16_t l : mesh->labels) {
    labelled += l != semslam::indoor::kUnknown;
    objects += l > semslam::indoor::kCeiling;
  }
  EXPECT_GT(labelled, mesh->num_vertices() / 4);
  EXPECT_GT(objects, 0u);
  ASSERT_TRUE(mesh->has_instances());  // the instance layer, map-wide ids
  size_t with_instance = 0;
  for (uint32_t id : mesh->instances) with_instance += id != 0;
  EXPECT_GT(with_instance, 0u);
  nlohmann::json run = nlohmann::json::parse(std::ifstream(dir / "fused" / "run.json"));
  EXPECT_EQ(run["results"]["frames_fused"], 4);
  EXPECT_GT(run["results"]["instances"].get<int>(), 0);
}

}  // namespace
