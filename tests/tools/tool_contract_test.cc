// What every tool shares: --config (YAML/JSON over the defaults, flags override it, unknown keys
// are errors), run.json with the same top-level fields whose "options" is a valid --config, and
// deprecated flag spellings that still work with a warning.
#include <fstream>
#include <map>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using testing::BinDir;
using testing::RunCommand;

std::string Bin(const std::string& tool) { return (BinDir() / tool).string(); }

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

std::set<std::string> Keys(const nlohmann::json& j) {
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  return keys;
}

// A small synthetic sequence shared by the tests of this file (generated once).
class ToolContractTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::ScratchRoot() / "ToolContractTest");
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    std::string out;
    const int rc = RunCommand(Bin("dataset") + " synth --out " + (Synth()).string() +
                                  " --frames 40 --seed 2 --width 320 --height 240 --no_progress --quiet",
                              &out);
    ASSERT_EQ(rc, 0) << out;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path Dir() { return *dir_; }
  static fs::path Synth() { return *dir_ / "synth"; }
  static fs::path* dir_;
};
fs::path* ToolContractTest::dir_ = nullptr;

TEST_F(ToolContractTest, EveryToolRejectsAnUnknownConfigKeyNamingFileAndKey) {
  const fs::path config = Dir() / "bad.yaml";
  WriteText(config, "# a typo must not be ignored\nno_such_option: 1\n");
  const std::string c = " --config " + config.string();
  const fs::path o = Dir() / "unused";
  std::vector<std::string> commands = {
      Bin("dataset") + " synth --out " + o.string() + c,
      Bin("dataset") + " convert " + Synth().string() + " " + o.string() + c,
      Bin("dataset") + " info " + Synth().string() + c,
      Bin("vio_run") + " --dataset " + Synth().string() + " --out " + o.string() + c,
      Bin("fuse_tsdf") + " --dataset " + Synth().string() + " --out " + o.string() + c,
      Bin("segment") + " --dataset " + Synth().string() + " --model_config m.yaml --out " + o.string() + c,
      Bin("eval_ate") + " --gt " + (Synth() / "groundtruth.txt").string() + " --est " +
          (Synth() / "groundtruth.txt").string() + " --out " + o.string() + c,
      Bin("eval_completeness") + " --rec " + (Synth() / "scene_mesh.ply").string() + " --gt " +
          (Synth() / "scene_mesh.ply").string() + " --out " + o.string() + c,
  };
  if (fs::exists(Bin("fuse_octree")))  // built with liboctomap-dev
    commands.push_back(Bin("fuse_octree") + " --dataset " + Synth().string() + " --out " + o.string() + c);
  if (fs::exists(Bin("map_objects")))  // built with PCL
    commands.push_back(Bin("map_objects") + " --dataset " + Synth().string() + " --segmentation " + Synth().string() +
                       " --out " + o.string() + c);
  if (fs::exists(Bin("eval_objects")))
    commands.push_back(Bin("eval_objects") + " --est " + (Synth() / "gt_objects.json").string() + " --gt " +
                       (Synth() / "gt_objects.json").string() + " --out " + o.string() + c);
  for (const auto& cmd : commands) {
    std::string out;
    EXPECT_EQ(RunCommand(cmd, &out), 2) << cmd << "\n" << out;
    EXPECT_NE(out.find("bad.yaml:2: unknown option 'no_such_option'"), std::string::npos) << cmd << "\n" << out;
    EXPECT_FALSE(fs::exists(o)) << cmd;
  }
}

TEST_F(ToolContractTest, RunJsonHasTheSameTopLevelFieldsForEveryTool) {
  const fs::path vio = Dir() / "vio", ate = Dir() / "ate", fusion = Dir() / "fusion", comp = Dir() / "comp",
                 conv = Dir() / "conv";
  const std::vector<std::string> commands = {
      Bin("vio_run") + " --dataset " + Synth().string() + " --out " + vio.string() + " --quiet",
      Bin("eval_ate") + " --gt " + (Synth() / "groundtruth.txt").string() + " --est " +
          (vio / "trajectory.txt").string() + " --out " + ate.string() + " --quiet",
      Bin("fuse_tsdf") + " --dataset " + Synth().string() + " --voxel_size_m 0.05 --out " + fusion.string() +
          " --quiet",
      Bin("eval_completeness") + " --rec " + (fusion / "mesh.ply").string() + " --gt " +
          (Synth() / "scene_mesh.ply").string() + " --out " + comp.string() + " --quiet",
      Bin("dataset") + " convert " + Synth().string() + " " + conv.string() + " --quiet",
  };
  for (const auto& cmd : commands) {
    std::string out;
    ASSERT_EQ(RunCommand(cmd, &out), 0) << cmd << "\n" << out;
  }
  const std::set<std::string> expected = {"command_line", "completed", "config", "finished_utc", "inputs",
                                          "options",      "peak_rss_mb", "results", "timings", "tool",
                                          "version",      "warnings"};
  const std::vector<std::pair<fs::path, std::string>> runs = {{Synth(), "dataset synth"}, {vio, "vio_run"},
                                                               {ate, "eval_ate"},         {fusion, "fuse_tsdf"},
                                                               {comp, "eval_completeness"}, {conv, "dataset convert"}};
  for (const auto& [dir, tool] : runs) {
    const nlohmann::json run = ReadJson(dir / "run.json");
    EXPECT_EQ(Keys(run), expected) << dir;
    EXPECT_EQ(run["tool"], tool);
    EXPECT_EQ(run["completed"], true);
    EXPECT_TRUE(run["options"].is_object() && !run["options"].empty()) << dir;
  }
}

// fuse_octree's run.json "options" (its own codec, in semslam::pipeline_octree) as a --config: the
// same options and the same map.
TEST_F(ToolContractTest, FuseOctreeRunJsonOptionsReproduceTheRun) {
  if (!fs::exists(Bin("fuse_octree"))) GTEST_SKIP() << "fuse_octree not built (liboctomap-dev absent)";
  const fs::path first = Dir() / "octree_first", second = Dir() / "octree_second";
  std::string out;
  ASSERT_EQ(RunCommand(Bin("fuse_octree") + " --dataset " + Synth().string() + " --resolution_m 0.1 --max_frames 4 " +
                           "--mode compatible --slice_z_m 0.2 0.6 --out " + first.string() + " --quiet",
                       &out),
            0)
      << out;
  nlohmann::json options = ReadJson(first / "run.json")["options"];
  options["out"] = second.string();
  const fs::path config = Dir() / "octree_from_run.json";
  WriteText(config, options.dump(2));
  ASSERT_EQ(RunCommand(Bin("fuse_octree") + " --config " + config.string() + " --quiet", &out), 0) << out;
  nlohmann::json a = ReadJson(first / "run.json"), b = ReadJson(second / "run.json");
  EXPECT_EQ(b["options"], options);
  EXPECT_EQ(a["results"]["occupied_voxels"], b["results"]["occupied_voxels"]);
  EXPECT_EQ(a["results"]["nodes"], b["results"]["nodes"]);
  EXPECT_TRUE(fs::exists(second / "slice.pgm"));  // the slice band came from the config
  EXPECT_EQ(options["mode"], "compatible");
}

TEST_F(ToolContractTest, RunJsonOptionsReproduceTheRunAsAConfig) {
  const fs::path first = Dir() / "ate_first", second = Dir() / "ate_second";
  std::string out;
  ASSERT_EQ(RunCommand(Bin("eval_ate") + " --gt " + (Synth() / "groundtruth.txt").string() + " --est " +
                           (Synth() / "groundtruth.txt").string() + " --align sim3 --delta 5 --no_plots --out " +
                           first.string() + " --quiet",
                       &out),
            0)
      << out;
  const fs::path config = Dir() / "from_run.json";
  WriteText(config, ReadJson(first / "run.json")["options"].dump(2));
  // Everything but the output folder comes from the config.
  ASSERT_EQ(RunCommand(Bin("eval_ate") + " --config " + config.string() + " --out " + second.string() + " --quiet",
                       &out),
            0)
      << out;
  nlohmann::json a = ReadJson(first / "results.json"), b = ReadJson(second / "results.json");
  EXPECT_EQ(a, b);
  EXPECT_EQ(ReadJson(second / "run.json")["options"]["evaluation"]["alignment"]["method"], "sim3");
  EXPECT_EQ(ReadJson(second / "run.json")["config"], config.string());
}

TEST_F(ToolContractTest, FlagsOverrideTheConfig) {
  const fs::path config = Dir() / "align.yaml";
  WriteText(config, "evaluation:\n  alignment:\n    method: origin\n  compute_rpe: false\n");
  const std::string base = Bin("eval_ate") + " --gt " + (Synth() / "groundtruth.txt").string() + " --est " +
                           (Synth() / "groundtruth.txt").string() + " --no_plots --quiet --config " + config.string();
  std::string out;
  ASSERT_EQ(RunCommand(base + " --out " + (Dir() / "cfg").string(), &out), 0) << out;
  ASSERT_EQ(RunCommand(base + " --align se3 --out " + (Dir() / "flag").string(), &out), 0) << out;
  const nlohmann::json cfg = ReadJson(Dir() / "cfg" / "run.json")["options"]["evaluation"];
  const nlohmann::json flag = ReadJson(Dir() / "flag" / "run.json")["options"]["evaluation"];
  EXPECT_EQ(cfg["alignment"]["method"], "origin");
  EXPECT_EQ(flag["alignment"]["method"], "se3");
  EXPECT_EQ(cfg["compute_rpe"], false);
  EXPECT_EQ(flag["compute_rpe"], false);  // what the flags do not name still comes from the config
}

TEST_F(ToolContractTest, DeprecatedSpellingsStillWorkWithAWarning) {
  const std::string base = Bin("eval_ate") + " --gt " + (Synth() / "groundtruth.txt").string() + " --est " +
                           (Synth() / "groundtruth.txt").string() + " --no_plots --quiet";
  std::string out;
  ASSERT_EQ(RunCommand(base + " --max_diff 0.005 --out " + (Dir() / "old").string(), &out), 0) << out;
  EXPECT_NE(out.find("warning: --max_diff is deprecated, use --max_time_diff_s"), std::string::npos) << out;
  ASSERT_EQ(RunCommand(base + " --max_time_diff_s 0.005 --out " + (Dir() / "new").string(), &out), 0) << out;
  EXPECT_EQ(out.find("deprecated"), std::string::npos) << out;
  EXPECT_EQ(ReadJson(Dir() / "old" / "run.json")["options"]["evaluation"]["association"]["max_diff_s"], 0.005);
  EXPECT_EQ(ReadJson(Dir() / "old" / "results.json"), ReadJson(Dir() / "new" / "results.json"));
}

// One spelling per concept (docs/conventions.md, "Option spellings"): no tool's --help offers an
// old spelling, and every tool that has the concept uses the same name.
TEST(OptionSpellings, OneSpellingPerConceptInEveryToolsHelp) {
  const std::vector<std::string> tools = {"dataset synth", "dataset convert", "dataset info", "vio_run", "segment",
                                          "fuse_tsdf", "eval_ate", "eval_completeness"};
  const std::vector<std::string> old_spellings = {"--voxel_size ", "--max_diff ", "--max_time_diff ",
                                                  "--max_pose_time_diff_s", "--depth_units ", "--tables ",
                                                  "--atlas_voxel ", "--observed_voxel_size "};
  std::map<std::string, std::string> help;
  for (const std::string& tool : tools) {
    std::string out;
    ASSERT_EQ(RunCommand(Bin(tool) + " --help", &out), 0) << tool << ": " << out;
    help[tool] = out;
    for (const std::string& old : old_spellings) EXPECT_EQ(out.find(old), std::string::npos) << tool << " offers " << old;
  }
  for (const char* tool : {"fuse_tsdf", "eval_ate", "dataset convert"})
    EXPECT_NE(help[tool].find("--max_time_diff_s"), std::string::npos) << tool;
  for (const char* tool : {"fuse_tsdf", "eval_completeness"})
    EXPECT_NE(help[tool].find("--voxel_size_m"), std::string::npos) << tool;
  for (const char* tool : {"fuse_tsdf", "vio_run", "dataset convert"})
    for (const char* flag : {"--first_frame", "--stride", "--max_frames"})
      EXPECT_NE(help[tool].find(flag), std::string::npos) << tool << " lacks " << flag;
}

TEST_F(ToolContractTest, FuseTsdfOldPoseToleranceSpellingWarns) {
  std::string out;
  ASSERT_EQ(RunCommand(Bin("fuse_tsdf") + " --dataset " + Synth().string() + " --trajectory " +
                           (Synth() / "groundtruth.txt").string() +
                           " --max_pose_time_diff_s 0.01 --max_frames 3 --voxel_size_m 0.05 --out " +
                           (Dir() / "fuse_old").string(),
                       &out),
            0)
      << out;
  EXPECT_NE(out.find("--max_pose_time_diff_s is deprecated, use --max_time_diff_s"), std::string::npos) << out;
  EXPECT_EQ(ReadJson(Dir() / "fuse_old" / "run.json")["options"]["max_pose_time_diff_s"], 0.01);
}

}  // namespace
}  // namespace semslam
