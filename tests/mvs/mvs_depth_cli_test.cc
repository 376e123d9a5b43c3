// End-to-end tests of the mvs_depth tool on a small synthetic terrain survey written here by the
// generator (synth layout, 160x120), including the bad-input errors.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/io/image_io.h"
#include "semslam/synth/synth.h"
#include "test_paths.h"

namespace semslam::mvs {
namespace {
namespace fs = std::filesystem;

fs::path TerrainDataset(const fs::path& dir) {
  synth::SynthOptions o;
  o.out_dir = dir;
  o.scene = synth::SceneKind::kTerrain;
  o.trajectory = "survey_nadir";
  o.width = 160;
  o.height = 120;
  o.frames = 9;
  o.camera_rate_hz = 1.0;
  o.terrain.size_m = 300.0;
  o.terrain.buildings = 0;
  o.terrain.trees = 0;
  o.terrain.texture_scale_m = 0.5;
  o.progress = SilentProgress();
  auto s = synth::RunSynth(o);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return dir;
}

std::string Tool() { return (testing::BinDir() / "mvs_depth").string(); }
const char* kFastFlags = " --min_depth_m 20 --max_depth_m 150 --keyframe_baseline_ratio 0.18 --max_views 4 "
                         "--iterations 3 --threads 2 --quiet";

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(MvsDepthCli, WritesDepthNormalsRunJsonAndMetricsForASyntheticSurvey) {
  const fs::path dir = testing::ScratchDir();
  const fs::path data = TerrainDataset(dir / "data");
  const fs::path out = dir / "out";
  std::string log;
  ASSERT_EQ(testing::RunCommand(Tool() + " --dataset " + data.string() + " --out " + out.string() + kFastFlags, &log),
            0)
      << log;
  const nlohmann::json run = ReadJson(out / "run.json");
  EXPECT_EQ(run["tool"], "mvs_depth");
  const nlohmann::json& keys = run["results"]["keyframes"];
  ASSERT_GE(keys.size(), 2u);
  EXPECT_TRUE(run["timings"]["patch_match_ms_per_keyframe"].is_object());
  EXPECT_EQ(run["timings"]["patch_match_ms_per_keyframe"].size(), keys.size());
  EXPECT_EQ(keys[0]["domain"], "global");
  EXPECT_EQ(keys[1]["domain"], "plane");  // the dynamic domain from the previous keyframe's depth
  for (const auto& k : keys) {
    const std::string name = k["frame"];
    auto depth = io::ReadFloatPfm(out / "depth" / (name + ".pfm"));
    ASSERT_TRUE(depth.ok()) << depth.status().ToString();
    EXPECT_EQ(depth->width(), 160);
    EXPECT_EQ(depth->height(), 120);
    auto normal = io::ReadFloatPfm(out / "normal" / (name + ".pfm"));
    ASSERT_TRUE(normal.ok());
    EXPECT_EQ(normal->channels(), 3);
    for (double r : k["source_baseline_ratios"]) {
      EXPECT_GE(r, 0.04);
      EXPECT_LE(r, 0.6);
    }
  }
  const nlohmann::json& m = run["results"]["depth_metrics"];
  ASSERT_TRUE(m.is_object());
  // End to end with 3 iterations and the first keyframe on the global range (89.6 % within 1 %,
  // density 77.6 % after the consistency filter here: the first and last keyframes' trailing /
  // leading strips are seen by no other keyframe); the >= 85 % bar of one keyframe on the dynamic
  // domain is PatchMatch.RecoversTerrainDepth...'s.
  EXPECT_GE(m["within_1pct"].get<double>(), 0.85);
  EXPECT_LE(m["outlier_rate"].get<double>(), 0.02);
  EXPECT_GE(m["density"].get<double>(), 0.7);
  EXPECT_TRUE(fs::exists(out / "depth_metrics.csv"));
  EXPECT_TRUE(fs::exists(out / "depth_metrics.md"));
  // The options block is a valid --config for the same tool.
  EXPECT_EQ(run["options"]["min_depth_m"].get<double>(), 20.0);
  EXPECT_TRUE(run["options"]["dynamic_domain"].get<bool>());
}

TEST(MvsDepthCli, BadInputExitsWithCode2AndOneLine) {
  const fs::path dir = testing::ScratchDir();
  const fs::path data = TerrainDataset(dir / "data");
  std::string log;
  // No dataset folder.
  EXPECT_EQ(testing::RunCommand(Tool() + " --dataset " + (dir / "absent").string() + " --out " +
                                    (dir / "o1").string() + " --quiet",
                                &log),
            2)
      << log;
  // Bad range.
  EXPECT_EQ(testing::RunCommand(Tool() + " --dataset " + data.string() + " --out " + (dir / "o2").string() +
                                    " --min_depth_m 50 --max_depth_m 10 --quiet",
                                &log),
            2);
  EXPECT_NE(log.find("--min_depth_m"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  // A missing colour image of the first keyframe.
  const fs::path broken = dir / "broken";
  fs::copy(data, broken, fs::copy_options::recursive);
  for (const auto& e : fs::directory_iterator(broken / "rgb")) {
    if (e.path().filename().string().rfind("1.000000", 0) == 0) fs::remove(e.path());
  }
  EXPECT_EQ(testing::RunCommand(Tool() + " --dataset " + broken.string() + " --out " + (dir / "o3").string() +
                                    kFastFlags,
                                &log),
            2)
      << log;
  EXPECT_NE(log.find("1.000000"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "o3" / "run.json"));
  // No poses: the dataset without its ground truth and no --trajectory.
  const fs::path unposed = dir / "unposed";
  fs::copy(data, unposed, fs::copy_options::recursive);
  fs::remove(unposed / "groundtruth.txt");
  EXPECT_EQ(testing::RunCommand(Tool() + " --dataset " + unposed.string() + " --out " + (dir / "o4").string() +
                                    " --quiet",
                                &log),
            2)
      << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
}

}  // namespace
}  // namespace semslam::mvs
