// The --compare / --baseline / --max_regression gate of eval_completeness, eval_objects and
// mvs_depth (issue 21 item 4; pipeline/compare_runs.h): each tool's real results table merged into
// one row per run folder (.../METHOD/SEQUENCE/), a gate that passes on the table it was made from
// and fails (exit 4, one line naming method, sequence and metric) on a doctored result, and clear
// errors for a results file of the wrong tool and a baseline of other columns.
#include <cmath>
#include <fstream>
#include <functional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/mesh.h"
#include "semslam/eval/depth_metrics.h"
#include "semslam/io/object_map_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/table.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using semslam::testing::RunCommand;
using semslam::testing::ScratchDir;
using semslam::testing::ShellQuoted;
using semslam::testing::ToolPath;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A copy of `from` (a results table) at `to` with `change` applied to the value of each row (a long
// table: metric, value[, source], named "metric (source)") or column (a wide table) it knows;
// ASSERTs that it changed `changes` values.
using CellChange = std::function<bool(const std::string& metric, io::TableCell* value)>;
void WriteDoctored(const fs::path& from, const fs::path& to, const std::string& metric_column, int changes,
                   const CellChange& change) {
  auto t = io::ReadResultTableJson(from);
  ASSERT_TRUE(t.ok()) << t.status().message();
  io::ResultTable out(t->columns());
  int changed = 0;
  for (auto row : t->rows()) {
    if (!metric_column.empty()) {
      std::string name = std::get<std::string>(row[0]);
      if (row.size() > 2) name += " (" + std::get<std::string>(row[2]) + ")";
      changed += change(name, &row[1]) ? 1 : 0;
    } else {
      for (size_t c = 1; c < row.size(); ++c) changed += change(t->columns()[c], &row[c]) ? 1 : 0;
    }
    ASSERT_TRUE(out.AddRow(row).ok());
  }
  ASSERT_EQ(changed, changes) << from;
  fs::create_directories(to.parent_path());
  ASSERT_TRUE(out.Write(to).ok());
}

double CellNumber(const io::TableCell& c) {
  if (const double* d = std::get_if<double>(&c)) return *d;
  return static_cast<double>(std::get<int64_t>(c));
}

// The three steps every tool's test shares: a baseline from `runs`, the gate passing on the same
// runs, and failing on `doctored` with each of `expected` in its log (and nothing of `absent`).
void ExpectGate(const std::string& tool, const std::vector<fs::path>& runs, const std::vector<fs::path>& doctored,
                const fs::path& dir, const std::vector<std::string>& expected, const std::string& absent) {
  std::string folders, now, log;
  for (const auto& r : runs) folders += " " + ShellQuoted(r);
  for (const auto& r : doctored) now += " " + ShellQuoted(r);
  const std::string bin = ToolPath(tool) + " --quiet --compare";
  ASSERT_EQ(RunCommand(bin + folders + " --out " + ShellQuoted(dir / "base"), &log), 0) << log;
  const fs::path baseline = dir / "base" / "compare_table.json";
  ASSERT_TRUE(fs::exists(baseline));
  EXPECT_TRUE(fs::exists(dir / "base" / "compare.md"));
  const std::string gate = " --baseline " + ShellQuoted(baseline) + " --out ";

  ASSERT_EQ(RunCommand(bin + folders + gate + ShellQuoted(dir / "gate_same"), &log), 0) << log;
  const nlohmann::json same = nlohmann::json::parse(ReadAll(dir / "gate_same" / "run.json"));
  EXPECT_TRUE(same.at("results").at("gate").at("passed").get<bool>());
  EXPECT_EQ(same.at("results").at("gate").at("rows_compared"), runs.size());
  EXPECT_GT(same.at("results").at("gate").at("values_compared").get<int>(), 0);

  EXPECT_EQ(RunCommand(bin + now + gate + ShellQuoted(dir / "gate_now"), &log), 4) << log;
  for (const auto& e : expected) {
    const std::string needle = e.rfind("method=", 0) == 0 ? tool + ": regression: " + e : e;  // a line, or a part of one
    EXPECT_NE(log.find(needle), std::string::npos) << needle << "\n" << log;
  }
  EXPECT_EQ(log.find(absent), std::string::npos) << log;
  EXPECT_NE(log.find(tool + ": error: the regression gate failed"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(dir / "gate_now" / "compare_table.json"));
  const nlohmann::json verdict = nlohmann::json::parse(ReadAll(dir / "gate_now" / "regression_table.json"));
  ASSERT_FALSE(verdict.at("rows").empty());
  EXPECT_EQ(verdict.at("rows").at(0).at("verdict"), "regressed");
  // A looser bound lets the same change pass.
  EXPECT_EQ(RunCommand(bin + now + " --max_regression 1000" + gate + ShellQuoted(dir / "gate_loose"), &log), 0) << log;
}

// A flat square [0,1]^2 at height z, two triangles.
Mesh CompareGateSquare(double z) {
  Mesh m;
  const float h = static_cast<float>(z);
  for (const auto& [x, y] : {std::pair<float, float>{0, 0}, {1, 0}, {1, 1}, {0, 1}}) m.vertices.emplace_back(x, y, h);
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TEST(CompareGateCli, EvalCompletenessGatesAccuracyAndFscore) {
  const fs::path dir = ScratchDir();
  ASSERT_TRUE(io::WritePly(dir / "gt.ply", CompareGateSquare(0)).ok());
  ASSERT_TRUE(io::WritePly(dir / "good.ply", CompareGateSquare(0.004)).ok());
  ASSERT_TRUE(io::WritePly(dir / "poor.ply", CompareGateSquare(0.02)).ok());
  std::string log;
  for (const char* m : {"good", "poor"}) {
    ASSERT_EQ(RunCommand(ToolPath("eval_completeness") + " --quiet --no_colored --density_per_m2 2000 --table_formats md,csv,json --rec " +
                             ShellQuoted(dir / (std::string(m) + ".ply")) + " --gt " + ShellQuoted(dir / "gt.ply") +
                             " --out " + ShellQuoted(dir / "runs" / m / "seq_a"),
                         &log),
              0)
        << log;
  }
  // "good" now 50 % less accurate and with half its F-score; "poor" as it was.
  const fs::path good = dir / "runs" / "good" / "seq_a" / "metrics_table.json";
  WriteDoctored(good, dir / "now" / "good" / "seq_a" / "metrics_table.json", "metric", 2,
                [](const std::string& name, io::TableCell* v) {
                  if (name == "accuracy.mean [m] (semslam)") *v = 1.5 * CellNumber(*v);
                  else if (name == "fscore@0.05m (Tanks and Temples)")
                    *v = 0.5 * CellNumber(*v);
                  else return false;
                  return true;
                });
  fs::create_directories(dir / "now" / "poor");
  fs::copy(dir / "runs" / "poor" / "seq_a", dir / "now" / "poor" / "seq_a");
  ExpectGate("eval_completeness", {dir / "runs" / "good" / "seq_a", dir / "runs" / "poor" / "seq_a"},
             {dir / "now" / "good" / "seq_a", dir / "now" / "poor" / "seq_a"}, dir,
             {"method=good, sequence=seq_a: accuracy.mean [m] ", "(+50.0 % worse, allowed 10.0 %)",
              "method=good, sequence=seq_a: fscore@0.05m (Tanks and Temples) 1 -> 0.5 (+50.0 % worse"},
             "method=poor");

  // Not an eval_completeness folder: the file and what was expected are named (exit 2).
  fs::create_directories(dir / "other" / "m" / "s");
  io::ResultTable wrong({"name", "number"});
  ASSERT_TRUE(wrong.AddRow({std::string("x"), 1.0}).ok());
  ASSERT_TRUE(wrong.Write(dir / "other" / "m" / "s" / "metrics_table.json").ok());
  EXPECT_EQ(RunCommand(ToolPath("eval_completeness") + " --compare " + ShellQuoted(dir / "other" / "m" / "s") +
                           " --out " + ShellQuoted(dir / "bad1"),
                       &log),
            2)
      << log;
  EXPECT_NE(log.find("metrics_table.json: no 'metric' and 'value' columns"), std::string::npos) << log;
  EXPECT_NE(log.find("eval_completeness run"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "bad1"));
  // A baseline whose gated column the new table lacks (compare like with like), and --baseline alone.
  WriteDoctored(dir / "base" / "compare_table.json", dir / "renamed.json", "", 0,
                [](const std::string&, io::TableCell*) { return false; });
  std::string text = ReadAll(dir / "renamed.json");
  for (size_t at = text.find("accuracy.mean [m]"); at != std::string::npos; at = text.find("accuracy.mean [m]", at))
    text.replace(at, 17, "accuracy.mean [cm]");
  std::ofstream(dir / "renamed.json") << text;
  EXPECT_EQ(RunCommand(ToolPath("eval_completeness") + " --compare " + ShellQuoted(dir / "runs" / "good" / "seq_a") +
                           " " + ShellQuoted(dir / "runs" / "poor" / "seq_a") + " --baseline " +
                           ShellQuoted(dir / "renamed.json") + " --out " + ShellQuoted(dir / "bad2"),
                       &log),
            2)
      << log;
  EXPECT_NE(log.find("the baseline's column 'accuracy.mean [cm]' is not in the new table"), std::string::npos) << log;
  EXPECT_EQ(RunCommand(ToolPath("eval_completeness") + " --baseline " + ShellQuoted(dir / "renamed.json") +
                           " --rec x.ply --gt y.ply --out " + ShellQuoted(dir / "bad3"),
                       &log),
            2)
      << log;
  EXPECT_NE(log.find("--baseline needs --compare"), std::string::npos) << log;
}

io::MapObjectRecord CompareGateObject(int64_t id, const std::string& cls, double x) {
  io::MapObjectRecord r;
  r.id = id;
  r.class_name = cls;
  r.score = 0.9;
  r.box.center = Eigen::Vector3d(x, 1, 0.4);
  r.box.size = Eigen::Vector3d(1.2, 0.6, 0.8);
  r.box.yaw = 0.2;
  return r;
}

TEST(CompareGateCli, EvalObjectsGatesApAndCentreError) {
  const fs::path dir = ScratchDir();
  io::ObjectMapFile gt, est;
  gt.objects = {CompareGateObject(1, "table", 0), CompareGateObject(2, "chair", 3)};
  est.objects = {CompareGateObject(1, "table", 0.05), CompareGateObject(2, "chair", 3.02)};
  ASSERT_TRUE(io::WriteObjectMapJson(dir / "gt.json", gt).ok());
  ASSERT_TRUE(io::WriteObjectMapJson(dir / "est.json", est).ok());
  std::string log;
  for (const char* seq : {"seq_a", "seq_b"}) {
    ASSERT_EQ(RunCommand(ToolPath("eval_objects") + " --quiet --est " + ShellQuoted(dir / "est.json") + " --gt " +
                             ShellQuoted(dir / "gt.json") + " --out " + ShellQuoted(dir / "runs" / "map" / seq),
                         &log),
              0)
        << log;
  }
  // seq_b: the centre error doubled and mAP@0.25 down by a fifth; seq_a as it was.
  WriteDoctored(dir / "runs" / "map" / "seq_b" / "objects_metrics.json",
                dir / "now" / "map" / "seq_b" / "objects_metrics.json", "metric", 2,
                [](const std::string& name, io::TableCell* v) {
                  if (name == "mean_center_error_m@0.25") *v = 2.0 * CellNumber(*v);
                  else if (name == "mAP@0.25") *v = 0.8 * CellNumber(*v);
                  else return false;
                  return true;
                });
  fs::create_directories(dir / "now" / "map");
  fs::copy(dir / "runs" / "map" / "seq_a", dir / "now" / "map" / "seq_a");
  ExpectGate("eval_objects", {dir / "runs" / "map" / "seq_a", dir / "runs" / "map" / "seq_b"},
             {dir / "now" / "map" / "seq_a", dir / "now" / "map" / "seq_b"}, dir,
             {"method=map, sequence=seq_b: mean_center_error_m@0.25 ", "(+100.0 % worse, allowed 10.0 %)",
              "method=map, sequence=seq_b: mAP@0.25 1 -> 0.8 (+20.0 % worse"},
             "sequence=seq_a");
  // A run missing from the new results fails too; two folders of one method and sequence are an error.
  EXPECT_EQ(RunCommand(ToolPath("eval_objects") + " --compare " + ShellQuoted(dir / "runs" / "map" / "seq_a") +
                           " --baseline " + ShellQuoted(dir / "base" / "compare_table.json") + " --out " +
                           ShellQuoted(dir / "one"),
                       &log),
            4)
      << log;
  EXPECT_NE(log.find("method=map, sequence=seq_b: in the baseline, missing from the new results"), std::string::npos)
      << log;
  EXPECT_EQ(RunCommand(ToolPath("eval_objects") + " --compare " + ShellQuoted(dir / "runs" / "map" / "seq_a") + " " +
                           ShellQuoted(dir / "runs" / "map" / "seq_a" / "objects_metrics.json") + " --out " +
                           ShellQuoted(dir / "twice"),
                       &log),
            2)
      << log;
  EXPECT_NE(log.find("a second run of method 'map' on sequence 'seq_a'"), std::string::npos) << log;
}

// mvs_depth's depth_metrics.json as mvs_depth writes it (eval::DepthMetricsTable; the gate reads row "all").
void WriteCompareGateDepthMetrics(const fs::path& dir, size_t within, double sum_sq) {
  eval::DepthMetrics m;
  m.gt_pixels = 1000;
  m.evaluated_pixels = 800;
  m.within = within;
  m.outliers = 40;
  m.delta_ok = 780;
  m.sum_sq_m2 = sum_sq;
  m.sum_abs_m = 8.0;
  m.sum_abs_rel = 4.0;
  fs::create_directories(dir);
  ASSERT_TRUE(eval::DepthMetricsTable({"000001"}, {m}).Write(dir / "depth_metrics.json").ok());
}

TEST(CompareGateCli, MvsDepthGatesRowAllOfItsDepthMetrics) {
  if (!fs::exists(ToolPath("mvs_depth"))) GTEST_SKIP() << "mvs_depth is not built";
  const fs::path dir = ScratchDir();
  WriteCompareGateDepthMetrics(dir / "runs" / "dynamic" / "s1", 600, 2.0);
  WriteCompareGateDepthMetrics(dir / "runs" / "global" / "s1", 500, 3.0);
  // dynamic: within 1 % from 75 % to 60 % of the evaluated pixels (20 % worse); RMSE as it was.
  WriteCompareGateDepthMetrics(dir / "now" / "dynamic" / "s1", 480, 2.0);
  WriteCompareGateDepthMetrics(dir / "now" / "global" / "s1", 500, 3.0);
  ExpectGate("mvs_depth", {dir / "runs" / "dynamic" / "s1", dir / "runs" / "global" / "s1"},
             {dir / "now" / "dynamic" / "s1", dir / "now" / "global" / "s1"}, dir,
             {"method=dynamic, sequence=s1: within_1pct_% 75 -> 60 (+20.0 % worse, allowed 10.0 %)"}, "rmse_m");
  std::string log;
  fs::create_directories(dir / "norow" / "m" / "s");
  io::ResultTable t({"image", "rmse_m"});
  ASSERT_TRUE(t.AddRow({std::string("000001"), 0.1}).ok());
  ASSERT_TRUE(t.Write(dir / "norow" / "m" / "s" / "depth_metrics.json").ok());
  EXPECT_EQ(RunCommand(ToolPath("mvs_depth") + " --compare " + ShellQuoted(dir / "norow" / "m" / "s") + " --out " +
                           ShellQuoted(dir / "bad"),
                       &log),
            2)
      << log;
  EXPECT_NE(log.find("no row with image 'all'"), std::string::npos) << log;
}

}  // namespace
}  // namespace semslam
