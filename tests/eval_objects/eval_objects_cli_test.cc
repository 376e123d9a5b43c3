// End-to-end tests of the eval_objects binary on small hand-written files: the metrics files,
// run.json, --dataset resolution, --config, and bad input (exit code 2, the file named).
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/io/object_map_io.h"
#include "semslam/io/table.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using semslam::testing::RunCommand;
using semslam::testing::ScratchDir;
using semslam::testing::ShellQuoted;
using semslam::testing::ToolPath;

io::MapObjectRecord CliObject(int64_t id, const std::string& cls, double x, double yaw) {
  io::MapObjectRecord r;
  r.id = id;
  r.class_name = cls;
  r.score = 0.9;
  r.box.center = Eigen::Vector3d(x, 1, 0.4);
  r.box.size = Eigen::Vector3d(1.2, 0.6, 0.8);
  r.box.yaw = yaw;
  return r;
}

// GT: a table and two chairs; GT tracks: each over 3 frames.
void WriteCliGroundTruth(const fs::path& dir) {
  io::ObjectMapFile gt;
  gt.objects = {CliObject(1, "table", 0, 0.3), CliObject(2, "chair", 3, 0), CliObject(3, "chair", 6, 1.0)};
  ASSERT_TRUE(io::WriteObjectMapJson(dir / "gt_objects.json", gt).ok());
  std::vector<io::TrackedBox> tracks;
  for (int f = 0; f < 3; ++f)
    for (const auto& o : gt.objects) tracks.push_back({0.1 * f, o.id, o.class_name, o.box});
  ASSERT_TRUE(io::WriteTracksTxt(dir / "gt_tracks.txt", tracks).ok());
}

double CliMetric(const fs::path& table_json, const std::string& name) {
  auto t = io::ReadResultTableJson(table_json);
  EXPECT_TRUE(t.ok()) << t.status().message();
  if (!t.ok()) return -1;
  for (const auto& row : t->rows())
    if (std::get<std::string>(row[0]) == name) {
      if (const double* d = std::get_if<double>(&row[1])) return *d;
      return static_cast<double>(std::get<int64_t>(row[1]));
    }
  ADD_FAILURE() << "no metric " << name;
  return -1;
}

TEST(EvalObjectsCli, GroundTruthAsEstimateScoresOne) {
  const fs::path dir = ScratchDir();
  WriteCliGroundTruth(dir);
  std::string out;
  const std::string cmd = ToolPath("eval_objects") + " --est " + ShellQuoted(dir / "gt_objects.json") +
                          " --dataset " + ShellQuoted(dir) + " --tracks " + ShellQuoted(dir / "gt_tracks.txt") +
                          " --out " + ShellQuoted(dir / "out") + " --quiet";
  ASSERT_EQ(RunCommand(cmd, &out), 0) << out;
  for (const char* f : {"objects_metrics.md", "objects_metrics.csv", "objects_metrics.json", "objects_classes.md",
                        "objects_matches.csv", "objects_matches.json", "run.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  const fs::path m = dir / "out" / "objects_metrics.json";
  EXPECT_DOUBLE_EQ(CliMetric(m, "mAP@0.25"), 1.0);
  EXPECT_DOUBLE_EQ(CliMetric(m, "mAP@0.5"), 1.0);
  EXPECT_DOUBLE_EQ(CliMetric(m, "mota"), 1.0);
  EXPECT_DOUBLE_EQ(CliMetric(m, "idf1"), 1.0);
  EXPECT_DOUBLE_EQ(CliMetric(m, "id_switches"), 0.0);
  std::ifstream run(dir / "out" / "run.json");
  const nlohmann::json j = nlohmann::json::parse(run);
  EXPECT_EQ(j["inputs"]["gt"], (dir / "gt_objects.json").string());
  EXPECT_EQ(j["results"]["detection"]["classes_with_gt"], 2);
  // run.json's options are a valid --config for the same tool.
  std::ofstream(dir / "config.json") << j["options"].dump();
  ASSERT_EQ(RunCommand(ToolPath("eval_objects") + " --config " + ShellQuoted(dir / "config.json") + " --out " +
                           ShellQuoted(dir / "out2") + " --quiet",
                       &out),
            0)
      << out;
  EXPECT_DOUBLE_EQ(CliMetric(dir / "out2" / "objects_metrics.json", "idf1"), 1.0);
}

TEST(EvalObjectsCli, PerturbedEstimateLosesTheStrictThreshold) {
  // The table shifted by 0.3 m along its 1.2 m side: IoU 0.9 / 1.5 = 0.6, a true positive at
  // 0.25 and 0.5; a chair shifted by 0.3 m across its 0.6 m side, with a lower score: IoU 1/3, a
  // TP at 0.25 only, ranked after the exact chair: chair AP@0.5 = 1/2, mAP@0.5 = (1 + 1/2) / 2.
  const fs::path dir = ScratchDir();
  WriteCliGroundTruth(dir);
  io::ObjectMapFile est;
  est.objects = {CliObject(1, "table", 0, 0.3), CliObject(2, "chair", 3, 0), CliObject(3, "chair", 6, 1.0)};
  est.objects[0].box.center += 0.3 * Eigen::Vector3d(std::cos(0.3), std::sin(0.3), 0);
  est.objects[1].box.center.y() += 0.3;
  est.objects[1].score = 0.5;
  ASSERT_TRUE(io::WriteObjectMapJson(dir / "est.json", est).ok());
  std::string out;
  ASSERT_EQ(RunCommand(ToolPath("eval_objects") + " --est " + ShellQuoted(dir / "est.json") + " --gt " +
                           ShellQuoted(dir / "gt_objects.json") + " --out " + ShellQuoted(dir / "out") + " --quiet",
                       &out),
            0)
      << out;
  const fs::path m = dir / "out" / "objects_metrics.json";
  EXPECT_DOUBLE_EQ(CliMetric(m, "mAP@0.25"), 1.0);
  EXPECT_NEAR(CliMetric(m, "mAP@0.5"), 0.75, 1e-12);
  EXPECT_NEAR(CliMetric(m, "mean_center_error_m@0.25"), (0.3 + 0.3) / 3, 1e-9);
  EXPECT_NEAR(CliMetric(m, "mean_yaw_error_deg@0.25"), 0.0, 1e-12);
}

TEST(EvalObjectsCli, BadInputNamesTheFile) {
  const fs::path dir = ScratchDir();
  WriteCliGroundTruth(dir);
  std::ofstream(dir / "broken.json") << "{\"format\": \"semslam.objects\", \"objects\": [";
  std::string out;
  EXPECT_EQ(RunCommand(ToolPath("eval_objects") + " --est " + ShellQuoted(dir / "broken.json") + " --gt " +
                           ShellQuoted(dir / "gt_objects.json") + " --out " + ShellQuoted(dir / "out"),
                       &out),
            2)
      << out;
  EXPECT_NE(out.find("broken.json"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out" / "run.json"));
  std::ofstream(dir / "bad_tracks.txt") << "0.0 1 chair 0 0 0 1 1\n";
  EXPECT_EQ(RunCommand(ToolPath("eval_objects") + " --est " + ShellQuoted(dir / "gt_objects.json") + " --dataset " +
                           ShellQuoted(dir) + " --tracks " + ShellQuoted(dir / "bad_tracks.txt") + " --out " +
                           ShellQuoted(dir / "out"),
                       &out),
            2)
      << out;
  EXPECT_NE(out.find("bad_tracks.txt"), std::string::npos) << out;
  EXPECT_EQ(RunCommand(ToolPath("eval_objects") + " --est " + ShellQuoted(dir / "gt_objects.json") + " --gt " +
                           ShellQuoted(dir / "gt_objects.json") + " --iou_thresholds 0,0.5 --out " +
                           ShellQuoted(dir / "out"),
                       &out),
            2)
      << out;
  EXPECT_NE(out.find("--iou_thresholds"), std::string::npos) << out;
}

}  // namespace
}  // namespace semslam
