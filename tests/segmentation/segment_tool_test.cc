// End-to-end: the `segment` binary on real models / images / 7-Scenes frames.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/label_set.h"
#include "semslam/io/image_io.h"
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

std::string Segment() { return (BinDir() / "segment").string(); }
std::string Config(const std::string& name) { return (SourceDir() / "configs" / "models" / name).string(); }

TEST(SegmentTool, ImagesWithEspnetWriteVocLabelsConfidenceAndRunJson) {
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "test_images" / "indoor_nyu_sample.png");
  const fs::path dir = ScratchDir();
  fs::create_directories(dir / "in");
  fs::copy_file(SharedModelsDir() / "test_images" / "indoor_nyu_sample.png", dir / "in" / "office.png");
  std::string out;
  const int rc = RunCommand(Segment() + " --images " + (dir / "in").string() + " --model_config " +
                                Config("espnetv2_voc.yaml") + " --models_root " + SharedModelsDir().string() +
                                " --out " + (dir / "out").string() + " --quiet --threads 2",
                            &out);
  ASSERT_EQ(rc, 0) << out;
  auto labels = semslam::io::ReadLabelPng(dir / "out" / "labels" / "office.png");
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  EXPECT_EQ(labels->width(), 512);
  EXPECT_EQ(labels->height(), 424);
  // Same sofa box as models_realdata_test (VOC id 18 = sofa).
  size_t sofa = 0, n = 0;
  for (int y = 220; y < 295; ++y)
    for (int x = 185; x < 300; ++x, ++n) sofa += labels->at(x, y) == 18;
  EXPECT_GT(sofa, n / 2);
  auto conf = semslam::io::ReadLabelPng(dir / "out" / "confidence" / "office.png");
  ASSERT_TRUE(conf.ok());
  EXPECT_GT(conf->at(250, 260), 32768);  // confident sofa
  auto set = semslam::LabelSet::ReadCsv(dir / "out" / "labels.csv");
  ASSERT_TRUE(set.ok()) << set.status().ToString();
  ASSERT_NE(set->FindById(18), nullptr);
  EXPECT_EQ(set->FindById(18)->name, "sofa");
  nlohmann::json run = nlohmann::json::parse(std::ifstream(dir / "out" / "run.json"));
  for (const char* stage : {"preprocess", "inference", "postprocess"})
    for (const char* stat : {"mean_ms", "median_ms", "p95_ms"}) EXPECT_TRUE(run["timings"][stage].contains(stat)) << stage;
  EXPECT_EQ(run["results"]["frames"], 1);
}

// The folder segment writes is read back through the codec, its manifest saying what it holds.
TEST(SegmentTool, OutputFolderReadsThroughTheCodecWithItsManifest) {
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "test_images" / "indoor_nyu_sample.png");
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "yolox_nano" / "yolox_nano.onnx");
  const fs::path dir = ScratchDir();
  fs::create_directories(dir / "in");
  fs::copy_file(SharedModelsDir() / "test_images" / "indoor_nyu_sample.png", dir / "in" / "office.png");
  std::string out;
  ASSERT_EQ(RunCommand(Segment() + " --images " + (dir / "in").string() + " --model_config " +
                           Config("espnetv2_voc.yaml") + " --models_root " + SharedModelsDir().string() + " --out " +
                           (dir / "seg").string() + " --topk 2 --quiet --threads 2",
                       &out),
            0)
      << out;
  auto seg = semslam::io::SegmentationFolderReader::Open(dir / "seg");
  ASSERT_TRUE(seg.ok()) << seg.status().ToString();
  EXPECT_TRUE(seg->has_manifest());
  EXPECT_EQ(seg->manifest().model, "espnetv2_s2.0_voc_384");  // configs/models/espnetv2_voc.yaml name
  EXPECT_EQ(seg->manifest().task, "segmentation");
  EXPECT_EQ(seg->manifest().topk, 2);
  EXPECT_TRUE(seg->manifest().confidence);
  EXPECT_FALSE(seg->manifest().indoor_ids);
  EXPECT_TRUE(seg->manifest().topk_ids_are_label_ids());
  auto labels = seg->ReadLabels("office", 512, 424);
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  auto conf = seg->ReadConfidence("office", 512, 424);
  ASSERT_TRUE(conf.ok()) << conf.status().ToString();
  auto topk = seg->ReadTopk("office", 512, 424);
  ASSERT_TRUE(topk.ok()) << topk.status().ToString();
  ASSERT_EQ(topk->k(), 2);
  size_t same = 0;
  for (int y = 0; y < 424; ++y)
    for (int x = 0; x < 512; ++x) {
      same += topk->ids.at(x, y, 0) == labels->at(x, y);
      EXPECT_GE(topk->probs.at(x, y, 0), topk->probs.at(x, y, 1));
      EXPECT_EQ(topk->probs.at(x, y, 0), conf->at(x, y));  // the argmax's probability, encoded once
    }
  EXPECT_EQ(same, 512u * 424u);  // plane 0 is the argmax

  ASSERT_EQ(RunCommand(Segment() + " --images " + (dir / "in").string() + " --model_config " +
                           Config("yolox_nano.yaml") + " --models_root " + SharedModelsDir().string() + " --out " +
                           (dir / "det").string() + " --quiet --threads 2",
                       &out),
            0)
      << out;
  auto det = semslam::io::SegmentationFolderReader::Open(dir / "det");
  ASSERT_TRUE(det.ok()) << det.status().ToString();
  EXPECT_EQ(det->manifest().task, "detection");
  EXPECT_FALSE(det->manifest().instances);  // images: no depth
  auto boxes = det->ReadDetections();
  ASSERT_TRUE(boxes.ok()) << boxes.status().ToString();
  ASSERT_EQ(boxes->frames.size(), 1u);
  EXPECT_EQ(boxes->frames[0].key, "office");
  EXPECT_FALSE(boxes->frames[0].t_ns.has_value());
  EXPECT_EQ(boxes->classes.size(), 80u);  // COCO
}

TEST(SegmentTool, BadInputsExitWithTwoAndNameTheFile) {
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "espnetv2_voc" / "classes.txt");
  const fs::path dir = ScratchDir();
  fs::create_directories(dir / "in");
  std::ofstream(dir / "in" / "x.txt") << "no images";
  std::string out;
  // Missing model file.
  std::ofstream(dir / "missing.yaml") << "task: segmentation\nmodel: nowhere/model.onnx\ninput: {width: 32, height: 32}\n"
                                         "class_file: espnetv2_voc/classes.txt\n";
  fs::copy_file(SharedModelsDir() / "test_images" / "dog.jpg", dir / "in" / "dog.jpg");
  EXPECT_EQ(RunCommand(Segment() + " --images " + (dir / "in").string() + " --model_config " +
                           (dir / "missing.yaml").string() + " --models_root " + SharedModelsDir().string() +
                           " --out " + (dir / "out").string(),
                       &out),
            2);
  EXPECT_NE(out.find("nowhere/model.onnx"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out" / "labels"));
  // Missing config.
  EXPECT_EQ(RunCommand(Segment() + " --images " + (dir / "in").string() + " --model_config " +
                           (dir / "nope.yaml").string() + " --out " + (dir / "out").string(),
                       &out),
            2);
  EXPECT_NE(out.find("nope.yaml"), std::string::npos) << out;
}

TEST(SegmentTool, SevenScenesIndoorAndDetections) {
  const fs::path scene = SharedDataDir() / "7scenes_redkitchen";
  SEMSLAM_REQUIRE_PATH(scene / "frame-000000.depth.png");
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "yolox_nano" / "yolox_nano.onnx");
  const fs::path dir = ScratchDir();
  std::string out;
  // Indoor ids: ESPNet classes mapped + floor / walls from depth, frames 0 and 100.
  ASSERT_EQ(RunCommand(Segment() + " --dataset " + scene.string() + " --model_config " +
                           Config("espnetv2_voc_320x256.yaml") + " --models_root " + SharedModelsDir().string() +
                           " --out " + (dir / "indoor").string() + " --indoor --stride 100 --max_frames 2 --quiet",
                       &out),
            0)
      << out;
  auto labels = semslam::io::ReadLabelPng(dir / "indoor" / "labels" / "frame-000000.png");
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  EXPECT_TRUE(fs::exists(dir / "indoor" / "labels" / "frame-000100.png"));
  EXPECT_FALSE(fs::exists(dir / "indoor" / "labels" / "frame-000001.png"));
  size_t floor = 0, wall = 0;
  for (size_t i = 0; i < labels->num_pixels(); ++i) {
    floor += labels->data()[i] == semslam::indoor::kFloor;
    wall += labels->data()[i] == semslam::indoor::kWall;
  }
  EXPECT_GT(floor, labels->num_pixels() / 20);
  EXPECT_GT(wall, labels->num_pixels() / 50);
  nlohmann::json run = nlohmann::json::parse(std::ifstream(dir / "indoor" / "run.json"));
  EXPECT_EQ(run["results"]["gravity_source"], "dataset x2");  // gravity-direction.txt + GT poses

  // Detections keyed by stamp (7-Scenes: frame N at N/30 s), with instance masks from depth.
  ASSERT_EQ(RunCommand(Segment() + " --dataset " + scene.string() + " --model_config " + Config("yolox_nano.yaml") +
                           " --models_root " + SharedModelsDir().string() + " --out " + (dir / "det").string() +
                           " --stride 30 --max_frames 2 --quiet",
                       &out),
            0)
      << out;
  nlohmann::json det = nlohmann::json::parse(std::ifstream(dir / "det" / "detections.json"));
  ASSERT_TRUE(det["frames"].contains("0.000000")) << det.dump(1);
  ASSERT_TRUE(det["frames"].contains("1.000000")) << det.dump(1);
  EXPECT_EQ(det["frames"]["1.000000"]["name"], "frame-000030");
  EXPECT_TRUE(fs::exists(dir / "det" / "instances" / "frame-000030.png"));
}

}  // namespace
