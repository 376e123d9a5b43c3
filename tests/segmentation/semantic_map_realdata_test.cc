// semantic_map (segment + fuse_tsdf in one process, docs/tools/semantic_map.md) with the shared
// ESPNetv2 320x256 model on a generated sequence: the pipelined run writes the mesh that
// `segment --stride 2` then `fuse_tsdf --labels` write (that the sequential run writes the same is
// FuseTsdfLabelProvider's test, in either thread, without a model: this test stays under 3 s).
// Skipped without the model.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "test_paths.h"

namespace {

namespace fs = std::filesystem;
using semslam::testing::BinDir;
using semslam::testing::RunCommand;
using semslam::testing::ScratchDir;
using semslam::testing::SharedModelsDir;
using semslam::testing::SourceDir;

TEST(SemanticMap, PipelinedRunWritesTheMeshOfSegmentThenFuse) {
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "espnetv2_voc" / "espnetv2_s2.0_pascal_320x256.onnx");
  const fs::path dir = ScratchDir();
  std::string out;
  ASSERT_EQ(RunCommand((BinDir() / "dataset").string() + " synth --out " + (dir / "data").string() +
                           " --frames 4 --width 160 --height 120 --no_progress --quiet",
                       &out),
            0)
      << out;
  const std::string model = " --model_config " +
                            (SourceDir() / "configs" / "models" / "espnetv2_voc_320x256.yaml").string() +
                            " --models_root " + SharedModelsDir().string();
  const std::string data = " --dataset " + (dir / "data").string();
  ASSERT_EQ(RunCommand((BinDir() / "segment").string() + data + model + " --indoor --stride 2 --threads 1 --quiet --out " +
                           (dir / "seg").string(),
                       &out),
            0)
      << out;
  ASSERT_EQ(RunCommand((BinDir() / "fuse_tsdf").string() + data + " --labels " + (dir / "seg").string() +
                           " --voxel_size_m 0.05 --quiet --out " + (dir / "two_tools").string(),
                       &out),
            0)
      << out;
  const std::string map = (BinDir() / "semantic_map").string() + data + model +
                          " --indoor --label_stride 2 --segment_threads 1 --voxel_size_m 0.05 --quiet --out ";
  ASSERT_EQ(RunCommand(map + (dir / "pipelined").string(), &out), 0) << out;

  const std::string reference = semslam::ReadFileToString(dir / "two_tools" / "mesh.ply").value();
  EXPECT_EQ(semslam::ReadFileToString(dir / "pipelined" / "mesh.ply").value(), reference);
  EXPECT_EQ(semslam::ReadFileToString(dir / "pipelined" / "labels.csv").value(),
            semslam::ReadFileToString(dir / "two_tools" / "labels.csv").value());
  {
    const auto run = nlohmann::json::parse(semslam::ReadFileToString(dir / "pipelined" / "run.json").value());
    EXPECT_EQ(run["results"]["mode"], "pipelined");
    EXPECT_EQ(run["results"]["frames_fused"], 4);
    EXPECT_EQ(run["results"]["frames_segmented"], 2);  // frames 0 and 2
    EXPECT_EQ(run["results"]["fuse"]["frames_without_labels"], 2);
    EXPECT_EQ(run["timings"]["segment"]["inference"]["count"], 2);
    EXPECT_EQ(run["options"]["label_stride"], 2);
  }
  // A detection model is refused, naming the config.
  EXPECT_EQ(RunCommand((BinDir() / "semantic_map").string() + data + " --model_config " +
                           (SourceDir() / "configs" / "models" / "yolox_nano.yaml").string() + " --models_root " +
                           SharedModelsDir().string() + " --quiet --out " + (dir / "det").string(),
                       &out),
            2)
      << out;
  EXPECT_NE(out.find("yolox_nano.yaml"), std::string::npos) << out;
}

}  // namespace
