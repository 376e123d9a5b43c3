// End-to-end tests of the eval_ate binary: the acceptance interface, outputs, --runs,
// --compare, and every diagnostic (exit code 2, one-line error, no output written).
#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "synthetic_cases.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using semslam::testing::BinDir;
using semslam::testing::RunCommand;
using semslam::testing::ScratchDir;

std::string Tool() { return (BinDir() / "eval_ate").string(); }

struct Pose {
  std::string stamp;  // decimal seconds as written
  Eigen::Vector3d p;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

void WriteTum(const fs::path& path, const std::vector<Pose>& poses,
              const std::string& header = "# t x y z qx qy qz qw") {
  std::ofstream f(path);
  f << header << "\n";
  f.precision(17);
  for (const auto& x : poses)
    f << x.stamp << " " << x.p.x() << " " << x.p.y() << " " << x.p.z() << " " << x.q.x() << " " << x.q.y() << " "
      << x.q.z() << " " << x.q.w() << "\n";
}

std::string Stamp(double base_s, int i, double rate_hz, int decimals, double jitter_s = 0) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, base_s + i / rate_hz + jitter_s);
  return buf;
}

json ReadJson(const fs::path& p) {
  std::ifstream f(p);
  return json::parse(f);
}

size_t FilesUnder(const fs::path& dir) {
  if (!fs::exists(dir)) return 0;
  size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

// GT at 30 Hz; estimate = inverse of a known Sim(3) applied to (GT + orthogonal noise), at
// slightly jittered stamps (all within max_diff of their GT stamp).
struct SyntheticPair {
  fs::path gt, est;
  double noise_rms;
  double scale_gt_from_est;
  size_t n;
};

SyntheticPair MakePair(const fs::path& dir, testing::Kind kind = testing::Kind::kSim3, size_t n = 240) {
  const auto c = testing::MakeCase(kind, n, 0.01, 99);
  std::vector<Pose> gt, est;
  for (size_t i = 0; i < n; ++i) {
    gt.push_back({Stamp(1305031102.0, static_cast<int>(i), 30.0, 6), c.gt[i]});
    est.push_back({Stamp(1305031102.0, static_cast<int>(i), 30.0, 4, (i % 3 == 0 ? 0.003 : -0.002)), c.est[i]});
  }
  SyntheticPair p{dir / "gt.txt", dir / "est.txt", c.noise_rms, c.gt_from_est.scale, n};
  WriteTum(p.gt, gt);
  WriteTum(p.est, est);
  return p;
}

TEST(EvalAteCli, AcceptanceInterfaceSim3) {
  const fs::path dir = ScratchDir();
  const auto p = MakePair(dir);
  const fs::path out = dir / "out";
  std::string log;
  const int rc = RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + p.est.string() +
                                " --align sim3 --max_diff 0.02 --out " + out.string(),
                            &log);
  ASSERT_EQ(rc, 0) << log;
  const json j = ReadJson(out / "results.json");
  EXPECT_NEAR(j["ate"]["rmse"].get<double>(), p.noise_rms, 1e-9);
  EXPECT_EQ(j["ate"]["pairs"].get<size_t>(), p.n);
  EXPECT_NEAR(j["scale"].get<double>(), p.scale_gt_from_est, 1e-9);
  EXPECT_NEAR(j["alignment"]["scale"].get<double>(), p.scale_gt_from_est, 1e-9);
  EXPECT_EQ(j["alignment"]["method"], "sim3");
  // Every output of the report.
  for (const char* f :
       {"results.json", "results.md", "results.csv", "results.tex", "results_table.json", "run.json", "aligned/est.txt",
        "plots/top_view.svg", "plots/ate_over_time.svg", "plots/relative_error_boxplot.svg"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream svg(out / "plots/top_view.svg");
  std::stringstream ss;
  ss << svg.rdbuf();
  EXPECT_NE(ss.str().find("<svg"), std::string::npos);
  EXPECT_NE(ss.str().find("<polyline"), std::string::npos);
  const json run = ReadJson(out / "run.json");
  EXPECT_EQ(run["tool"], "eval_ate");
  // run.json "options" is the EvalAteOptions JSON (a valid --config): the alignment is nested.
  EXPECT_EQ(run["options"]["evaluation"]["alignment"]["method"], "sim3");
}

TEST(EvalAteCli, Se3AndPosYawAndNone) {
  const fs::path dir = ScratchDir();
  auto p = MakePair(dir, testing::Kind::kSe3);
  std::string log;
  ASSERT_EQ(RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + p.est.string() + " --align se3 --out " +
                           (dir / "se3").string(),
                       &log),
            0)
      << log;
  EXPECT_NEAR(ReadJson(dir / "se3/results.json")["ate"]["rmse"].get<double>(), p.noise_rms, 1e-9);
  EXPECT_DOUBLE_EQ(ReadJson(dir / "se3/results.json")["scale"].get<double>(), 1.0);

  p = MakePair(dir, testing::Kind::kPosYaw);
  ASSERT_EQ(RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + p.est.string() + " --align posyaw --out " +
                           (dir / "posyaw").string(),
                       &log),
            0)
      << log;
  EXPECT_NEAR(ReadJson(dir / "posyaw/results.json")["ate"]["rmse"].get<double>(), p.noise_rms, 1e-9);
  // Without alignment the error is at least the offset between the frames.
  ASSERT_EQ(RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + p.est.string() + " --align none --out " +
                           (dir / "none").string(),
                       &log),
            0)
      << log;
  EXPECT_GT(ReadJson(dir / "none/results.json")["ate"]["rmse"].get<double>(), 1.0);
}

TEST(EvalAteCli, TimeWindowAndOffset) {
  const fs::path dir = ScratchDir();
  const auto p = MakePair(dir);
  std::string log;
  // 30 Hz from t0 with jitter +3 ms (i % 3 == 0) / -2 ms: [2 s, 4.01 s] holds frames 60..120.
  ASSERT_EQ(RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + p.est.string() +
                           " --align sim3 --t_start 2 --t_end 4.01 --out " + (dir / "w").string(),
                       &log),
            0)
      << log;
  EXPECT_EQ(ReadJson(dir / "w/results.json")["ate"]["pairs"].get<size_t>(), 61u);
  // A 100 s offset moves every estimate away from the GT: no pairs, exit 2, and the hint names
  // the offset that aligns the starts (GT start - estimate start = -0.003 s).
  const int rc = RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + p.est.string() +
                                " --align sim3 --offset 100 --out " + (dir / "o").string(),
                            &log);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(log.find("--offset -0.003000"), std::string::npos) << log;
  EXPECT_EQ(FilesUnder(dir / "o"), 0u);
}

TEST(EvalAteCli, RunsAndCompare) {
  const fs::path dir = ScratchDir();
  const auto p = MakePair(dir);
  // A second run identical to the first, a third with disjoint stamps (a failed run).
  fs::copy_file(p.est, dir / "run2.txt");
  WriteTum(dir / "run3.txt", {{"10.0", Eigen::Vector3d(0, 0, 0)}, {"10.1", Eigen::Vector3d(1, 0, 0)}});
  std::string log;
  ASSERT_EQ(RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + p.est.string() + " --runs " + p.est.string() +
                           " " + (dir / "run2.txt").string() + " " + (dir / "run3.txt").string() +
                           " --align sim3 --success_threshold 0.1 --out " + (dir / "a").string(),
                       &log),
            0)
      << log;
  const json j = ReadJson(dir / "a/results.json");
  EXPECT_EQ(j["runs"]["count"].get<int>(), 3);
  EXPECT_EQ(j["runs"]["successes"].get<int>(), 2);
  EXPECT_NEAR(j["runs"]["ate_rmse_m"]["median"].get<double>(), p.noise_rms, 1e-9);
  EXPECT_FALSE(j["runs"]["runs"][2]["evaluated"].get<bool>());

  ASSERT_EQ(RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + p.est.string() +
                           " --names other --align se3 --sequence seq2 --out " + (dir / "b").string(),
                       &log),
            0)
      << log;
  ASSERT_EQ(RunCommand(Tool() + " --compare " + (dir / "a/results.json").string() + " " + (dir / "b").string() +
                           " --out " + (dir / "cmp").string(),
                       &log),
            0)
      << log;
  std::ifstream md(dir / "cmp/compare.md");
  std::stringstream ss;
  ss << md.rdbuf();
  EXPECT_NE(ss.str().find("| est |"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("| other |"), std::string::npos) << ss.str();
  EXPECT_TRUE(fs::exists(dir / "cmp/compare_ate_rmse.csv"));
  EXPECT_TRUE(fs::exists(dir / "cmp/compare.tex"));
}

// ------------------------------------------------------------------------------------------
// Diagnostics: exit code 2, a message that says why, nothing written.
struct Diag {
  std::string name;
  std::vector<Pose> est;
  std::string align;
  std::string expect;
};

TEST(EvalAteCli, EveryDiagnosticExitsWithCode2AndWritesNothing) {
  const fs::path dir = ScratchDir();
  const auto p = MakePair(dir);
  std::vector<Diag> cases;
  {
    // ns stamps in a TUM file (which holds seconds): 1e9 times too large.
    std::vector<Pose> e;
    for (int i = 0; i < 20; ++i)
      e.push_back({std::to_string(1305031102000000000LL + i * 33333333LL), Eigen::Vector3d(i, i * i, 0)});
    cases.push_back({"ns_in_tum", e, "se3", "nanoseconds"});
  }
  {
    std::vector<Pose> e;
    for (int i = 0; i < 20; ++i) e.push_back({Stamp(5000.0, i, 30, 6), Eigen::Vector3d(i, i * i, 0)});
    cases.push_back({"disjoint", e, "se3", "disjoint"});
  }
  cases.push_back({"too_few",
                   {{Stamp(1305031102.0, 0, 30, 6), Eigen::Vector3d(0, 0, 0)},
                    {Stamp(1305031102.0, 1, 30, 6), Eigen::Vector3d(1, 0, 0)}},
                   "se3",
                   "too few pairs"});
  {
    std::vector<Pose> e;
    for (int i = 0; i < 20; ++i) e.push_back({Stamp(1305031102.0, i, 30, 6), Eigen::Vector3d(i, 2 * i, 3 * i)});
    cases.push_back({"collinear_sim3", e, "sim3", "degenerate geometry for Sim(3)"});
  }
  cases.push_back({"duplicated",
                   {{"1305031102.000000", Eigen::Vector3d(0, 0, 0)},
                    {"1305031102.033333", Eigen::Vector3d(1, 0, 0)},
                    {"1305031102.033333", Eigen::Vector3d(1, 1, 0)},
                    {"1305031102.066667", Eigen::Vector3d(1, 1, 1)}},
                   "se3",
                   "duplicated stamp"});
  cases.push_back({"unsorted",
                   {{"1305031102.000000", Eigen::Vector3d(0, 0, 0)},
                    {"1305031102.066667", Eigen::Vector3d(1, 0, 0)},
                    {"1305031102.033333", Eigen::Vector3d(1, 1, 0)},
                    {"1305031102.100000", Eigen::Vector3d(1, 1, 1)}},
                   "se3",
                   "unsorted"});
  {
    std::vector<Pose> e;
    for (int i = 0; i < 5; ++i) e.push_back({Stamp(1305031102.0, i, 30, 6), Eigen::Vector3d(i, i * i, 1)});
    e[3].q = Eigen::Quaterniond(0.9, 0.1, 0.1, 0.1);  // norm 0.916
    cases.push_back({"non_unit_quaternion", e, "se3", "quaternion is not unit"});
  }
  {
    // Seconds in a EuRoC CSV (which holds ns): read as ns, 1e9 times too small.
    std::ofstream f(dir / "s_in_euroc.csv");
    f << "#timestamp [ns],p_x,p_y,p_z,q_w,q_x,q_y,q_z\n";
    for (int i = 0; i < 8; ++i) f << 1305031102 + i << "," << i << "," << i * i << ",0,1,0,0,0\n";
  }
  cases.push_back({"s_in_euroc", {}, "se3", "nanoseconds"});
  for (const auto& c : cases) {
    const fs::path est = dir / (c.name + (c.est.empty() ? ".csv" : ".txt"));
    if (!c.est.empty()) WriteTum(est, c.est);
    const fs::path out = dir / ("out_" + c.name);
    std::string log;
    const int rc = RunCommand(
        Tool() + " --gt " + p.gt.string() + " --est " + est.string() + " --align " + c.align +
            " --duplicate_stamps error --out " + out.string(),
        &log);
    EXPECT_EQ(rc, 2) << c.name << ": " << log;
    EXPECT_NE(log.find(c.expect), std::string::npos) << c.name << ": " << log;
    EXPECT_NE(log.find("eval_ate: error:"), std::string::npos) << c.name;
    EXPECT_EQ(FilesUnder(out), 0u) << c.name << " left output behind";
  }
  // Duplicates are accepted when asked to resolve them like evaluate_ate.py (last wins).
  std::string log;
  EXPECT_EQ(RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + (dir / "duplicated.txt").string() +
                           " --align none --duplicate_stamps last --out " + (dir / "dup_last").string(),
                       &log),
            0)
      << log;
  // Usage errors: missing file, unknown alignment.
  EXPECT_EQ(RunCommand(Tool() + " --gt " + (dir / "nope.txt").string() + " --est " + p.est.string() + " --out " +
                           (dir / "x").string(),
                       &log),
            2);
  EXPECT_EQ(RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + p.est.string() + " --align foo --out " +
                           (dir / "x").string(),
                       &log),
            2);
  EXPECT_EQ(FilesUnder(dir / "x"), 0u);
}


// Positions near the double range: the errors overflow to inf / NaN. Every metric path is an error
// (exit 2) naming the estimate, never a results.json with null metrics.
TEST(EvalAteCli, NonFiniteResultsAreErrorsNamingTheEstimate) {
  const fs::path dir = ScratchDir();
  const auto p = MakePair(dir, testing::Kind::kSim3, 60);
  struct Case {
    std::string name;
    double x, y;  // x alternates in sign
    std::string flags;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"huge_none", 1e308, 1e308, "--align none", "pose pair 0"},
      {"huge_none_no_aligned", 1e308, 1e308, "--align none --no_aligned", "pose pair 0"},
      {"huge_se3_no_aligned", 1e308, 1e308, "--no_aligned", "not finite"},
      // Every error is finite (1e154 m) but the sum of their squares is not.
      {"squares_overflow", 0, 1e154, "--align none", "ate.rmse is inf"},
  };
  for (const auto& c : cases) {
    std::vector<Pose> est;
    for (int i = 0; i < 60; ++i)
      est.push_back({Stamp(1305031102.0, i, 30.0, 6), Eigen::Vector3d((i % 2 ? 1 : -1) * c.x, c.y, 0)});
    const fs::path e = dir / (c.name + ".txt");
    WriteTum(e, est);
    const fs::path out = dir / ("out_" + c.name);
    std::string log;
    const int rc = RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + e.string() + " " + c.flags + " --out " +
                                  out.string(),
                              &log);
    EXPECT_EQ(rc, 2) << c.name << ": " << log;
    EXPECT_NE(log.find(e.string()), std::string::npos) << c.name << ": " << log;
    EXPECT_NE(log.find(c.expect), std::string::npos) << c.name << ": " << log;
    EXPECT_EQ(log.find("null"), std::string::npos) << c.name << ": " << log;
    EXPECT_FALSE(fs::exists(out / "results.json")) << c.name;
    EXPECT_FALSE(fs::exists(out / "results.md")) << c.name;
  }
  // As one of --runs, the same estimate is a failed run, not an error.
  std::string log;
  ASSERT_EQ(RunCommand(Tool() + " --gt " + p.gt.string() + " --est " + p.est.string() + " --runs " +
                           (dir / "huge_none.txt").string() + " " + p.est.string() + " --align none --out " +
                           (dir / "runs").string(),
                       &log),
            0)
      << log;
  const json r = ReadJson(dir / "runs" / "results.json");
  ASSERT_EQ(r["runs"]["runs"].size(), 2u);
  EXPECT_FALSE(r["runs"]["runs"][0]["evaluated"].get<bool>());
  EXPECT_NE(r["runs"]["runs"][0]["failure"].get<std::string>().find("not finite"), std::string::npos) << r.dump(2);
  EXPECT_TRUE(r["runs"]["runs"][1]["evaluated"].get<bool>());
}

}  // namespace
}  // namespace semslam
