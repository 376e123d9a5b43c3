// Issue 15 items 6 and 11 with the tools as the docs show them: where the models root and the
// data dir are looked for (and what the error says when they are not found), `dataset info` on
// the project's own terrain data, `dataset synth --geo` on an indoor scene, progress rates, and
// `dataset synth` logging like the other tools.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/progress.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;


// stdout and stderr of a command, apart.
struct RunResult {
  int rc = -1;
  std::string out, err;
};
RunResult RunSplit(const std::string& cmd, const fs::path& dir) {
  RunResult r;
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  r.rc = semslam::testing::RunCommand("( (" + cmd + ") >" + testing::ShellQuoted(out) + " 2>" + testing::ShellQuoted(err) + " )");
  std::ifstream o(out), e(err);
  r.out.assign(std::istreambuf_iterator<char>(o), std::istreambuf_iterator<char>());
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  return r;
}

std::string Synth(const fs::path& dir, const std::string& extra) {
  return testing::ToolPath("dataset") + " synth --out " + testing::ShellQuoted(dir) + " --frames 6 --width 96 --height 72 " + extra;
}

// ---- item 6: models root and data dir -----------------------------------------------------------

// segment --dataset D --model_config configs/models/espnetv2_voc.yaml --out O (docs/tools/segment.md)
// with $SEMSLAM_MODELS_DIR pointing at a folder without the models: the error names the config,
// the models root as an absolute path, --models_root and SEMSLAM_MODELS_DIR.
TEST(ModelsRoot, MissingModelsNameTheRootTheOptionAndTheEnvVar) {
  const fs::path dir = semslam::testing::ScratchDir();
  fs::create_directories(dir / "empty_models");
  const std::string config = (semslam::testing::SourceDir() / "configs" / "models" / "espnetv2_voc.yaml").string();
  const RunResult r = RunSplit("cd " + testing::ShellQuoted(dir) + " && SEMSLAM_MODELS_DIR=empty_models " + testing::ToolPath("segment") + " --images " +
                             testing::ShellQuoted(dir) + " --model_config " + testing::ShellQuoted(config) + " --out " + testing::ShellQuoted(dir / "seg"),
                         dir);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("espnetv2_voc.yaml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((dir / "empty_models").string()), std::string::npos) << r.err;  // absolute
  EXPECT_NE(r.err.find("$SEMSLAM_MODELS_DIR"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--models_root"), std::string::npos) << r.err;
}

// --models_root given as a relative path that does not exist: the message names it absolute.
TEST(ModelsRoot, RelativeModelsRootIsNamedAbsolute) {
  const fs::path dir = semslam::testing::ScratchDir();
  const std::string config = (semslam::testing::SourceDir() / "configs" / "models" / "espnetv2_voc.yaml").string();
  const RunResult r = RunSplit("cd " + testing::ShellQuoted(dir) + " && " + testing::ToolPath("segment") + " --images " + testing::ShellQuoted(dir) + " --model_config " +
                             testing::ShellQuoted(config) + " --models_root no_such_models --out " + testing::ShellQuoted(dir / "seg"),
                         dir);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find((dir / "no_such_models").string() + " does not exist"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--models_root"), std::string::npos) << r.err;
}

// A config whose relative model file is in neither root: segment --images DIR --model_config FILE
// --models_root ROOT --out OUT (docs/tools/segment.md) names the models root, the config's folder
// (both absolute), the option and the env var; with no --models_root, the default's candidates.
TEST(ModelsRoot, MissingModelFileNamesTheSearchedRootsAndTheOption) {
  const fs::path dir = semslam::testing::ScratchDir();
  fs::create_directories(dir / "models");
  fs::create_directories(dir / "configs");
  fs::create_directories(dir / "images");
  std::ofstream(dir / "configs" / "net.yaml") << "task: segmentation\nmodel: nets/missing.onnx\n"
                                                 "input: {width: 32, height: 32}\nclasses: [background, sofa]\n";
  const std::string segment = testing::ToolPath("segment") + " --images images --model_config configs/net.yaml";
  const RunResult r = RunSplit("cd " + testing::ShellQuoted(dir) + " && " + segment + " --models_root models --out seg", dir);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find((dir / "models" / "nets" / "missing.onnx").string() + " does not exist"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("models root " + (dir / "models").string() + " (--models_root)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the config's folder " + (dir / "configs").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pass --models_root DIR"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("SEMSLAM_MODELS_DIR"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  // No --models_root: $SEMSLAM_MODELS_DIR is the root, named as such.
  const RunResult d = RunSplit("cd " + testing::ShellQuoted(dir) + " && SEMSLAM_MODELS_DIR=models " + segment + " --out seg", dir);
  EXPECT_EQ(d.rc, 2) << d.err;
  EXPECT_NE(d.err.find((dir / "models").string() + " [$SEMSLAM_MODELS_DIR]"), std::string::npos) << d.err;
  EXPECT_NE(d.err.find("the config's folder " + (dir / "configs").string()), std::string::npos) << d.err;
  EXPECT_NE(d.err.find("--models_root"), std::string::npos) << d.err;
}

// The config's folder is the second root: a model beside its config is found there (a dummy file
// here, so loading it is the error, naming the path that was found).
TEST(ModelsRoot, ModelBesideTheConfigIsFound) {
  const fs::path dir = semslam::testing::ScratchDir();
  fs::create_directories(dir / "models");
  fs::create_directories(dir / "configs" / "nets");
  fs::create_directories(dir / "images");
  std::ofstream(dir / "configs" / "nets" / "beside.onnx") << "not a network";
  std::ofstream(dir / "configs" / "net.yaml") << "task: segmentation\nmodel: nets/beside.onnx\n"
                                                 "input: {width: 32, height: 32}\nclasses: [background, sofa]\n";
  const RunResult r = RunSplit("cd " + testing::ShellQuoted(dir) + " && " + testing::ToolPath("segment") +
                                   " --images images --model_config configs/net.yaml --models_root models --out seg",
                               dir);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("cannot load model file " + (dir / "configs" / "nets" / "beside.onnx").string()),
            std::string::npos)
      << r.err;
}

// `dataset list` run from a folder whose ../shared/data exists (the docs' default, as the tests
// and segment's models root use it) reports that folder, absolute, and finds the datasets in it.
TEST(DataDir, DatasetListUsesSharedDataFromTheCurrentDirectory) {
  const fs::path dir = semslam::testing::ScratchDir();
  fs::create_directories(dir / "repo");
  fs::create_directories(dir / "shared" / "data" / "tum_fr1_xyz");
  const RunResult r =
      RunSplit("cd " + testing::ShellQuoted(dir / "repo") + " && env -u SEMSLAM_DATA_DIR " + testing::ToolPath("dataset") + " list --json", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_EQ(j["data_dir"], (dir / "shared" / "data").string());
  EXPECT_NE(j["data_dir_source"].get<std::string>().find("current directory"), std::string::npos);
  bool local = false;
  for (const auto& d : j["datasets"])
    if (d["name"] == "tum_fr1_xyz") local = d["local"].get<bool>();
  EXPECT_TRUE(local);
  // $SEMSLAM_DATA_DIR wins, made absolute.
  const RunResult e = RunSplit("cd " + testing::ShellQuoted(dir) + " && SEMSLAM_DATA_DIR=shared " + testing::ToolPath("dataset") + " list", dir);
  ASSERT_EQ(e.rc, 0) << e.err;
  EXPECT_NE(e.out.find("data dir: " + (dir / "shared").string() + " ($SEMSLAM_DATA_DIR"), std::string::npos) << e.out;
}

// ---- item 11 ------------------------------------------------------------------------------------

// dataset synth --scene terrain, then dataset info: its depth (200 units/m, ~60 m median) is not
// called implausible; depth of a TUM-scale folder far beyond its range still is (tum_fixture_test).
TEST(DepthPlausibility, TerrainSynthIsNotImplausible) {
  const fs::path dir = semslam::testing::ScratchDir();
  RunResult r = RunSplit(Synth(dir / "terrain", "--scene terrain --no_progress --quiet"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  r = RunSplit(testing::ToolPath("dataset") + " info " + testing::ShellQuoted(dir / "terrain") + " --json", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_EQ(j["depth"]["units_per_metre"], 200.0);
  EXPECT_GT(j["depth"]["median_m"].get<double>(), 20.0);  // beyond the old fixed 20 m bound
  for (const auto& d : j["diagnostics"]) EXPECT_NE(d["code"], "depth_scale_implausible") << d.dump();
  EXPECT_EQ(r.err.find("implausible"), std::string::npos) << r.err;
}

// dataset synth --geo with the indoor scene: exit 2 naming --geo, nothing written.
TEST(SynthGeo, GeoWithTheIndoorSceneIsAnError) {
  const fs::path dir = semslam::testing::ScratchDir();
  const RunResult r = RunSplit(Synth(dir / "room", "--geo --no_progress"), dir);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("--geo"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--scene terrain"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "room" / "groundtruth.txt"));
}

TEST(ProgressFormat, RateIsSensibleForSlowAndShortSteps) {
  ProgressInfo p;
  p.label = "mesh";
  p.done = 1;
  p.total = 1;
  p.elapsed_s = 25.0;
  p.rate_per_s = 0.04;
  EXPECT_EQ(FormatProgress(p), "[1/1] mesh  done in 25.0 s");  // one item: no rate
  p.done = 3;
  p.total = 10;
  p.elapsed_s = 60.0;
  p.rate_per_s = 0.05;
  p.eta_s = 140.0;
  EXPECT_EQ(FormatProgress(p), "[3/10] mesh  20.0 s each  ETA 140 s");  // slow: seconds per item, not 0.1/s
  p.done = 40;
  p.total = 100;
  p.elapsed_s = 2.0;
  p.rate_per_s = 20.0;
  p.eta_s = 3.0;
  EXPECT_EQ(FormatProgress(p), "[40/100] mesh  20.0/s  ETA 3 s");  // as before
  p.done = 5;
  p.total = 5;
  p.elapsed_s = 0.01;
  p.rate_per_s = 500.0;
  EXPECT_EQ(FormatProgress(p), "[5/5] mesh  done in 0.0 s");  // too short to time
}

// dataset synth logs like the other tools: "[info] ..." lines without timestamps, and --quiet
// leaves none of them (the closing summary and the progress included).
TEST(SynthLogging, LinesLikeTheOtherToolsAndQuietHonoured) {
  const fs::path dir = semslam::testing::ScratchDir();
  RunResult r = RunSplit(Synth(dir / "a", ""), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("[info] dataset synth: 6 frames"), std::string::npos) << r.err;
  EXPECT_FALSE(std::regex_search(r.err, std::regex(R"(\d{4}-\d{2}-\d{2} \d{2}:\d{2}:\d{2})"))) << r.err;
  for (const char* quiet : {"--quiet", "--quiet --no_progress"}) {
    r = RunSplit(Synth(dir / "b", quiet), dir);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.err, "") << quiet;
  }
  // --quiet before the subcommand too (a common flag).
  r = RunSplit(testing::ToolPath("dataset") + " --quiet synth --out " + testing::ShellQuoted(dir / "c") + " --frames 6 --width 96 --height 72", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

}  // namespace
}  // namespace semslam
