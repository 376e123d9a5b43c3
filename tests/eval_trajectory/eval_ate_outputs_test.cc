// eval_ate's outputs as the docs (docs/tools/eval_ate.md) show them, run through the binary:
// alignment.txt (the acceptance interface read by eval_completeness --transform), aligned.txt,
// the posyaw tilt warning, table names, the RPE unit, --runs rows, the frame warnings and the
// plots.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/rigid3.h"
#include "semslam/eval/reconstruction_align.h"
#include "semslam/io/trajectory_io.h"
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
  std::string stamp;
  Eigen::Vector3d p;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

void WriteTum(const fs::path& path, const std::vector<Pose>& poses) {
  std::ofstream f(path);
  f << "# t x y z qx qy qz qw\n";
  f.precision(17);
  for (const auto& x : poses)
    f << x.stamp << " " << x.p.x() << " " << x.p.y() << " " << x.p.z() << " " << x.q.x() << " " << x.q.y() << " "
      << x.q.z() << " " << x.q.w() << "\n";
}

std::string Stamp(int i, double rate_hz = 30.0) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", 1305031102.0 + i / rate_hz);
  return buf;
}

json ReadJson(const fs::path& p) {
  std::ifstream f(p);
  return json::parse(f);
}

std::string ReadText(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// GT = gt_from_est * estimate + orthogonal noise (synthetic_cases.h), at the same stamps.
struct Pair {
  fs::path gt, est;
  testing::Case c;
};
Pair MakePair(const fs::path& dir, testing::Kind kind, const std::string& est_name = "est.txt", uint32_t seed = 7) {
  Pair p{dir / "gt.txt", dir / est_name, testing::MakeCase(kind, 200, 0.01, seed)};
  std::vector<Pose> gt, est;
  const Eigen::Quaterniond r = p.c.gt_from_est.rotation;
  for (size_t i = 0; i < p.c.est.size(); ++i) {
    // Orientations: the estimate's body rotates slowly; the GT's is the aligned one.
    const Eigen::Quaterniond qe(Eigen::AngleAxisd(0.01 * static_cast<double>(i), Eigen::Vector3d(0.2, 0.3, 1).normalized()));
    est.push_back({Stamp(static_cast<int>(i)), p.c.est[i], qe});
    gt.push_back({Stamp(static_cast<int>(i)), p.c.gt[i], (r * qe).normalized()});
  }
  WriteTum(p.gt, gt);
  WriteTum(p.est, est);
  return p;
}

int EvalAte(const std::string& args, std::string* log) { return RunCommand(Tool() + " " + args, log); }

// ------------------------------------------------------------------------------------------
// Item 2 of issue 15: A/alignment.txt is gt_from_est in ReadTransformFile's format.

TEST(EvalAteAlignmentFile, Sim3AlignmentRoundTripsThroughReadTransformFile) {
  const fs::path dir = ScratchDir();
  const Pair p = MakePair(dir, testing::Kind::kSim3);
  std::string log;
  // docs/tools/eval_ate.md: eval_ate --gt GT --est EST --align sim3 --out A
  ASSERT_EQ(EvalAte("--gt " + p.gt.string() + " --est " + p.est.string() + " --align sim3 --out " + (dir / "A").string(),
                &log),
            0)
      << log;
  const fs::path a = dir / "A" / "alignment.txt";
  ASSERT_TRUE(fs::exists(a)) << log;
  const std::string text = ReadText(a);
  EXPECT_NE(text.find("# "), std::string::npos);
  EXPECT_NE(text.find("method sim3"), std::string::npos) << text;
  EXPECT_NE(text.find("pairs 200"), std::string::npos) << text;
  EXPECT_NE(text.find("scale "), std::string::npos) << text;
  auto m = eval::ReadTransformFile(a);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  // The same transform as results.json's alignment (printed to full precision there too).
  const json j = ReadJson(dir / "A" / "results.json");
  const auto& al = j["alignment"];
  const auto q = al["rotation_xyzw"].get<std::vector<double>>();
  const auto t = al["translation"].get<std::vector<double>>();
  const Sim3d s(al["scale"].get<double>(), Eigen::Quaterniond(q[3], q[0], q[1], q[2]), Eigen::Vector3d(t[0], t[1], t[2]));
  EXPECT_LT((*m - s.ToMatrix()).cwiseAbs().maxCoeff(), 1e-12) << *m;
  // The known Sim(3): scale 0.37 in the top-left block.
  EXPECT_NEAR(std::cbrt(m->topLeftCorner<3, 3>().determinant()), p.c.gt_from_est.scale, 1e-9);
  EXPECT_LT((*m - p.c.gt_from_est.ToMatrix()).cwiseAbs().maxCoeff(), 1e-6);

  // Applying it to the estimate reproduces aligned/est.txt and aligned.txt.
  auto est = io::ReadTrajectory(p.est);
  ASSERT_TRUE(est.ok());
  for (const char* name : {"aligned/est.txt", "aligned.txt"}) {
    auto aligned = io::ReadTrajectory(dir / "A" / name);
    ASSERT_TRUE(aligned.ok()) << name << ": " << aligned.status().ToString();
    ASSERT_EQ(aligned->size(), est->size()) << name;
    const double scale = std::cbrt(m->topLeftCorner<3, 3>().determinant());
    const Eigen::Matrix3d rot = m->topLeftCorner<3, 3>() / scale;
    for (size_t i = 0; i < est->size(); ++i) {
      ASSERT_EQ(aligned->stamp(i), est->stamp(i));
      const Eigen::Vector3d pos = m->topLeftCorner<3, 3>() * est->pose(i).translation + m->topRightCorner<3, 1>();
      EXPECT_LT((pos - aligned->pose(i).translation).norm(), 1e-9) << name << " pose " << i;
      const Eigen::Matrix3d r = rot * est->pose(i).rotation.toRotationMatrix();
      EXPECT_LT((r - aligned->pose(i).rotation.toRotationMatrix()).cwiseAbs().maxCoeff(), 1e-9) << name << " " << i;
    }
  }
}

TEST(EvalAteAlignmentFile, EveryEstimateGetsItsOwnAlignmentFile) {
  const fs::path dir = ScratchDir();
  const Pair p = MakePair(dir, testing::Kind::kSe3);
  const Pair p2 = MakePair(dir, testing::Kind::kSim3, "est2.txt", 11);  // rewrites gt.txt: same stamps, other GT
  // p2's GT is in gt.txt now; p's estimate is just another estimate of it.
  std::string log;
  ASSERT_EQ(EvalAte("--gt " + p2.gt.string() + " --est " + p2.est.string() + " " + p.est.string() +
                    " --names first second --align sim3 --out " + (dir / "A").string(),
                &log),
            0)
      << log;
  const fs::path a = dir / "A";
  ASSERT_TRUE(fs::exists(a / "alignments" / "first.txt"));
  ASSERT_TRUE(fs::exists(a / "alignments" / "second.txt"));
  EXPECT_EQ(ReadText(a / "alignment.txt"), ReadText(a / "alignments" / "first.txt"));
  EXPECT_NE(ReadText(a / "alignments" / "second.txt"), ReadText(a / "alignments" / "first.txt"));
  EXPECT_EQ(ReadText(a / "aligned.txt"), ReadText(a / "aligned" / "first.txt"));
  auto second = eval::ReadTransformFile(a / "alignments" / "second.txt");
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  const json j = ReadJson(a / "results.json");
  EXPECT_NEAR(std::cbrt(second->topLeftCorner<3, 3>().determinant()), j["estimates"][1]["scale"].get<double>(), 1e-12);
  // --no_aligned keeps the alignment files (the acceptance interface), drops the trajectories.
  ASSERT_EQ(EvalAte("--gt " + p2.gt.string() + " --est " + p2.est.string() + " --align se3 --no_aligned --out " +
                    (dir / "B").string(),
                &log),
            0)
      << log;
  EXPECT_TRUE(fs::exists(dir / "B" / "alignment.txt"));
  EXPECT_FALSE(fs::exists(dir / "B" / "aligned.txt"));
}

// An estimate whose world frame is a camera's (x right, y down, z forward): its vertical is -y.
TEST(EvalAteAlignmentFile, PosYawWarnsWhenTheEstimateVerticalIsNotGravity) {
  const fs::path dir = ScratchDir();
  // GT: a wavy loop at 30 Hz, z up.
  const Eigen::Quaterniond world_from_cam0(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
  std::vector<Pose> gt, est;
  for (int i = 0; i < 300; ++i) {
    const double a = 2 * M_PI * i / 300.0;
    const Eigen::Vector3d pg(3 * std::cos(a), 2 * std::sin(a), 0.4 * std::sin(3 * a));
    const Eigen::Quaterniond qg(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
    gt.push_back({Stamp(i), pg, qg});
    // Estimate in the first camera's frame: p_cam0 = cam0_from_world * p_world.
    est.push_back({Stamp(i), world_from_cam0.inverse() * (pg - Eigen::Vector3d(3, 0, 0)),
                   (world_from_cam0.inverse() * qg).normalized()});
  }
  WriteTum(dir / "gt.txt", gt);
  WriteTum(dir / "cam.txt", est);
  std::string log;
  ASSERT_EQ(EvalAte("--gt " + (dir / "gt.txt").string() + " --est " + (dir / "cam.txt").string() +
                    " --align posyaw --out " + (dir / "posyaw").string(),
                &log),
            0)
      << log;
  EXPECT_NE(log.find("not gravity"), std::string::npos) << log;
  EXPECT_NE(log.find("use --align se3 or --align sim3"), std::string::npos) << log;
  EXPECT_NE(log.find("90.0 deg"), std::string::npos) << log;
  const json j = ReadJson(dir / "posyaw" / "results.json");
  EXPECT_NEAR(j["alignment"]["vertical_tilt_deg"].get<double>(), 90.0, 1e-6);
  const json run = ReadJson(dir / "posyaw" / "run.json");
  bool recorded = false;
  for (const auto& w : run["warnings"]) recorded |= w.get<std::string>().find("not gravity") != std::string::npos;
  EXPECT_TRUE(recorded) << run["warnings"].dump();
  // se3 finds the rotation: no warning, and the ATE is zero.
  ASSERT_EQ(EvalAte("--gt " + (dir / "gt.txt").string() + " --est " + (dir / "cam.txt").string() +
                    " --align se3 --out " + (dir / "se3").string(),
                &log),
            0)
      << log;
  EXPECT_EQ(log.find("not gravity"), std::string::npos) << log;
  EXPECT_LT(ReadJson(dir / "se3" / "results.json")["ate"]["rmse"].get<double>(), 1e-9);
  // A gravity-aligned estimate (yaw offset only): posyaw without a warning.
  const Pair y = MakePair(dir, testing::Kind::kPosYaw, "yaw.txt");
  ASSERT_EQ(EvalAte("--gt " + y.gt.string() + " --est " + y.est.string() + " --align posyaw --out " +
                    (dir / "yaw").string(),
                &log),
            0)
      << log;
  EXPECT_EQ(log.find("not gravity"), std::string::npos) << log;
  EXPECT_LT(ReadJson(dir / "yaw" / "results.json")["alignment"]["vertical_tilt_deg"].get<double>(), 1.0);
}


// ------------------------------------------------------------------------------------------
// Item 7 of issue 15: table labels from the run, the alignment in the pivot, the RPE delta in
// every table, KITTI's rotation error per 100 m, --runs rows.

// A helix: frames [first, last) of 300 at 30 Hz, positions shifted by `offset`.
std::vector<Pose> Helix(int first, int last, const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  std::vector<Pose> out;
  for (int i = first; i < last; ++i) {
    const double a = 2 * M_PI * i / 300.0;
    out.push_back({Stamp(i), Eigen::Vector3d(3 * std::cos(a), 2 * std::sin(a), 0.3 * a) + offset,
                   Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()))});
  }
  return out;
}

void WriteText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// A dataset folder <dir>/<seq> with groundtruth.txt, and a vio_run-like output <dir>/<run>/
// trajectory.txt whose run.json names the dataset.
fs::path MakeSequenceAndRun(const fs::path& dir, const std::string& seq, const std::string& run, double noise) {
  fs::create_directories(dir / seq);
  WriteTum(dir / seq / "groundtruth.txt", Helix(0, 300));
  std::vector<Pose> est = Helix(0, 300, Eigen::Vector3d(1, 2, 3));
  for (size_t i = 0; i < est.size(); ++i) est[i].p.x() += (i % 2 ? noise : -noise);
  fs::create_directories(dir / run);
  WriteTum(dir / run / "trajectory.txt", est);
  WriteText(dir / run / "run.json", "{\"tool\": \"vio_run\", \"config\": \"\", \"inputs\": {\"dataset\": \"" +
                                        (dir / seq).string() + "\"}, \"completed\": true}\n");
  return dir / run / "trajectory.txt";
}

TEST(EvalAteTables, NamesComeFromTheRunAndThePivotKeepsEveryAlignment) {
  const fs::path dir = ScratchDir();
  const fs::path e1 = MakeSequenceAndRun(dir, "V1_01_easy", "vio_v101", 0.01);
  const fs::path e2 = MakeSequenceAndRun(dir, "MH_01_easy", "vio_mh01", 0.02);
  std::string log;
  // eval_ate --gt SEQ/groundtruth.txt --est RUN/trajectory.txt --out A (docs: "Names in tables")
  for (const auto& [gt, est, out, flags] : std::vector<std::tuple<std::string, fs::path, std::string, std::string>>{
           {"V1_01_easy", e1, "a1", "--align se3"},
           {"MH_01_easy", e2, "a2", "--align se3"},
           {"V1_01_easy", e1, "a3", "--align none"},
           {"V1_01_easy", e1, "a4", "--align se3 --delta 2 --delta_unit m"}}) {
    ASSERT_EQ(EvalAte("--gt " + (dir / gt / "groundtruth.txt").string() + " --est " + est.string() + " " + flags +
                      " --out " + (dir / out).string(),
                  &log),
              0)
        << log;
  }
  const json a1 = ReadJson(dir / "a1" / "results.json");
  EXPECT_EQ(a1["estimates"][0]["name"], "vio_run");
  EXPECT_EQ(a1["sequence"], "V1_01_easy");
  EXPECT_TRUE(fs::exists(dir / "a1" / "aligned" / "vio_run.txt"));
  // The RPE delta and unit: in results.json and in the RPE columns' headers.
  EXPECT_EQ(a1["rpe"]["delta"].get<double>(), 1.0);
  EXPECT_EQ(a1["rpe"]["delta_unit"], "f");
  const std::string md = ReadText(dir / "a1" / "results.md");
  EXPECT_NE(md.find("rpe_trans_rmse_m [per 1 f]"), std::string::npos) << md;
  EXPECT_NE(md.find("rpe_rot_rmse_deg [per 1 f]"), std::string::npos) << md;
  EXPECT_NE(md.find("kitti_r_err_deg_per_100m"), std::string::npos) << md;
  EXPECT_NE(ReadText(dir / "a4" / "results.csv").find("rpe_trans_rmse_m [per 2 m]"), std::string::npos);

  ASSERT_EQ(EvalAte("--compare " + (dir / "a1").string() + " " + (dir / "a2").string() + " " + (dir / "a3").string() +
                    " " + (dir / "a4").string() + " --out " + (dir / "cmp").string(),
                &log),
            0)
      << log;
  // The pivot: one row per (method, alignment), one column per sequence, nothing overwritten.
  const json pivot = json::parse(ReadText(dir / "cmp" / "compare_ate_rmse_table.json"));
  const auto cols = pivot["columns"].get<std::vector<std::string>>();
  EXPECT_EQ(cols, (std::vector<std::string>{"method", "align", "V1_01_easy", "MH_01_easy"}));
  std::map<std::string, json> rows;
  for (const auto& r : pivot["rows"]) rows[r["method"].get<std::string>() + "/" + r["align"].get<std::string>()] = r;
  ASSERT_TRUE(rows.count("vio_run/se3")) << pivot.dump(1);
  ASSERT_TRUE(rows.count("vio_run/none")) << pivot.dump(1);
  EXPECT_NEAR(rows["vio_run/se3"]["V1_01_easy"].get<double>(), a1["ate"]["rmse"].get<double>(), 1e-12);
  EXPECT_NEAR(rows["vio_run/se3"]["MH_01_easy"].get<double>(),
              ReadJson(dir / "a2" / "results.json")["ate"]["rmse"].get<double>(), 1e-12);
  EXPECT_GT(rows["vio_run/none"]["V1_01_easy"].get<double>(), 3.0);
  // a4 repeats (vio_run, se3, V1_01_easy): its own row, named after its folder, with a warning.
  ASSERT_TRUE(rows.count("vio_run (a4)/se3")) << pivot.dump(1);
  EXPECT_NE(log.find("a second 'vio_run' row"), std::string::npos) << log;
  // Different RPE deltas are separate columns of compare.*.
  const std::string cmp = ReadText(dir / "cmp" / "compare.md");
  EXPECT_NE(cmp.find("rpe_trans_rmse_m [per 1 f]"), std::string::npos) << cmp;
  EXPECT_NE(cmp.find("rpe_trans_rmse_m [per 2 m]"), std::string::npos) << cmp;
}

TEST(EvalAteTables, GenericGtStemsAreNamedAfterTheirFolder) {
  const fs::path dir = ScratchDir();
  fs::create_directories(dir / "office" / "mav0" / "state_groundtruth_estimate0");
  WriteTum(dir / "office" / "mav0" / "state_groundtruth_estimate0" / "data.txt", Helix(0, 100));
  WriteTum(dir / "est.txt", Helix(0, 100));
  std::string log;
  ASSERT_EQ(EvalAte("--gt " + (dir / "office" / "mav0" / "state_groundtruth_estimate0" / "data.txt").string() +
                    " --est " + (dir / "est.txt").string() + " --out " + (dir / "a").string(),
                &log),
            0)
      << log;
  const json j = ReadJson(dir / "a" / "results.json");
  EXPECT_EQ(j["sequence"], "office");
  EXPECT_EQ(j["estimates"][0]["name"], "est");  // no run.json: the file stem
}

TEST(EvalAteRuns, SubRangeRunsAreCompleteAndEveryRunIsARowOfResultsMd) {
  const fs::path dir = ScratchDir();
  WriteTum(dir / "gt.txt", Helix(0, 300));
  // Two runs over the first half of the GT, one that loses tracking after 60 frames, one with no
  // matching stamps.
  WriteTum(dir / "r1.txt", Helix(0, 150));
  WriteTum(dir / "r2.txt", Helix(0, 150, Eigen::Vector3d(0.001, 0, 0)));
  WriteTum(dir / "r3.txt", Helix(0, 60));
  WriteTum(dir / "r4.txt", {{"10.0", Eigen::Vector3d(0, 0, 0)}, {"10.1", Eigen::Vector3d(1, 0, 0)}});
  const std::string runs = " --runs " + (dir / "r1.txt").string() + " " + (dir / "r2.txt").string() + " " +
                           (dir / "r3.txt").string() + " " + (dir / "r4.txt").string();
  std::string log;
  // docs: eval_ate --gt GT --runs run1.txt run2.txt ... --success_threshold_m 0.05 --out DIR
  ASSERT_EQ(EvalAte("--gt " + (dir / "gt.txt").string() + runs + " --success_threshold_m 0.05 --out " +
                    (dir / "a").string(),
                &log),
            0)
      << log;
  const json j = ReadJson(dir / "a" / "results.json");
  EXPECT_EQ(j["runs"]["successes"].get<int>(), 2) << j["runs"].dump(1);
  EXPECT_EQ(j["runs"]["completion_span"], "runs");
  EXPECT_NEAR(j["runs"]["runs"][0]["completion"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j["runs"]["runs"][2]["completion"].get<double>(), 59.0 / 149.0, 1e-5);
  EXPECT_NE(j["runs"]["runs"][2]["failure"].get<std::string>().find("completion"), std::string::npos);
  EXPECT_EQ(j["runs"]["runs"][0]["name"], "r1");
  const std::string md = ReadText(dir / "a" / "results.md");
  EXPECT_NE(md.find("run_success"), std::string::npos) << md;
  EXPECT_NE(md.find("run_failure"), std::string::npos) << md;
  for (const char* name : {"| r1 |", "| r2 |", "| r3 |", "| r4 |"}) EXPECT_NE(md.find(name), std::string::npos) << md;
  EXPECT_NE(md.find("completion 0.396 < 0.900"), std::string::npos) << md;
  EXPECT_NE(md.find("no matching"), std::string::npos) << md;
  EXPECT_NE(ReadText(dir / "a" / "plots" / "runs_ate_rmse_boxplot.svg").find("ATE RMSE over 4 runs (2 successful)"),
            std::string::npos);
  // --completion_span gt: completion over the whole GT, so no run reaches 0.9.
  ASSERT_EQ(EvalAte("--gt " + (dir / "gt.txt").string() + runs + " --completion_span gt --out " + (dir / "b").string(),
                &log),
            0)
      << log;
  EXPECT_EQ(ReadJson(dir / "b" / "results.json")["runs"]["successes"].get<int>(), 0);
}

// ------------------------------------------------------------------------------------------
// Item 8 of issue 15: frame traps. An estimate of another body (IMU vs camera) has a constant
// rotation error that no alignment removes: eval_ate says so.
TEST(EvalAteFrames, ConstantRotationOffsetWarnsAboutBodyVersusCameraFrame) {
  const fs::path dir = ScratchDir();
  // EuRoC-like cam0 extrinsic: ~90 deg about z plus a small tilt, 5 cm lever arm.
  const Rigid3d body_from_cam(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) *
                                                 Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX())),
                              Eigen::Vector3d(-0.02, -0.06, 0.01));
  std::vector<Pose> body = Helix(0, 300), cam;
  for (auto& b : body) {
    b.q = Eigen::Quaterniond(Eigen::AngleAxisd(std::sin(b.p.z()), Eigen::Vector3d::UnitX())) * b.q;  // vary roll
    const Rigid3d world_from_cam = Rigid3d(b.q.normalized(), b.p) * body_from_cam;
    cam.push_back({b.stamp, world_from_cam.translation, world_from_cam.rotation});
  }
  WriteTum(dir / "gt_cam.txt", cam);
  WriteTum(dir / "est_body.txt", body);
  std::string log;
  ASSERT_EQ(EvalAte("--gt " + (dir / "gt_cam.txt").string() + " --est " + (dir / "est_body.txt").string() +
                    " --align se3 --out " + (dir / "a").string(),
                &log),
            0)
      << log;
  EXPECT_NE(log.find("constant rotation offset"), std::string::npos) << log;
  EXPECT_NE(log.find("--gt_frame body"), std::string::npos) << log;
  const json run = ReadJson(dir / "a" / "run.json");
  ASSERT_EQ(run["warnings"].size(), 1u) << run["warnings"].dump();
  EXPECT_NEAR(ReadJson(dir / "a" / "results.json")["ate_rotation_deg"]["median"].get<double>(), 90.0, 3.0);
  // The same body: no warning.
  ASSERT_EQ(EvalAte("--gt " + (dir / "est_body.txt").string() + " --est " + (dir / "est_body.txt").string() +
                    " --align se3 --out " + (dir / "b").string(),
                &log),
            0)
      << log;
  EXPECT_EQ(log.find("constant rotation offset"), std::string::npos) << log;
  // A large but varying rotation error (a bad estimate, not a frame offset): no warning either.
  std::vector<Pose> bad = body;
  for (size_t i = 0; i < bad.size(); ++i)
    bad[i].q = (Eigen::Quaterniond(Eigen::AngleAxisd(0.02 * static_cast<double>(i), Eigen::Vector3d::UnitY())) * bad[i].q)
                   .normalized();
  WriteTum(dir / "bad.txt", bad);
  ASSERT_EQ(EvalAte("--gt " + (dir / "est_body.txt").string() + " --est " + (dir / "bad.txt").string() +
                    " --align se3 --out " + (dir / "c").string(),
                &log),
            0)
      << log;
  EXPECT_EQ(log.find("constant rotation offset"), std::string::npos) << log;
  EXPECT_GT(ReadJson(dir / "c" / "results.json")["ate_rotation_deg"]["median"].get<double>(), 20.0);
  // --gt_frame body needs a dataset folder.
  EXPECT_EQ(EvalAte("--gt " + (dir / "gt_cam.txt").string() + " --est " + (dir / "est_body.txt").string() +
                    " --gt_frame body --out " + (dir / "d").string(),
                &log),
            2)
      << log;
  EXPECT_NE(log.find("--gt_frame body needs a dataset folder"), std::string::npos) << log;
}

// ------------------------------------------------------------------------------------------
// Item 10 of issue 15 (trajectory plots): legends, colours, the top view's plane, gaps, mean and
// median lines, the new over-time plots. The SVG text is parsed.

double ViewBoxWidth(const std::string& svg) {
  const size_t v = svg.find("viewBox=\"0 0 ");
  return v == std::string::npos ? 0 : std::stod(svg.substr(v + 13));
}

// The x of the <text> element holding exactly `label`, and the stroke of the legend line before it.
struct LegendHit {
  bool found = false;
  double x = 0;
  std::string stroke;
};
LegendHit FindLegend(const std::string& svg, const std::string& label) {
  LegendHit h;
  const size_t end = svg.find(">" + label + "</text>");
  if (end == std::string::npos) return h;
  const size_t t = svg.rfind("<text x=\"", end);
  const size_t line = svg.rfind("stroke=\"", t);
  if (t == std::string::npos || line == std::string::npos) return h;
  h.found = true;
  h.x = std::stod(svg.substr(t + 9));
  h.stroke = svg.substr(line + 8, 7);
  return h;
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(EvalAtePlots, LegendsColoursPlaneGapsAndOverTimePlots) {
  const fs::path dir = ScratchDir();
  // KITTI-like: the loop lies in x-z, y (vertical) barely changes.
  std::vector<Pose> gt, est;
  for (int i = 0; i < 300; ++i) {
    const double a = 2 * M_PI * i / 300.0;
    gt.push_back({Stamp(i), Eigen::Vector3d(30 * std::cos(a), 0.2 * std::sin(3 * a), 20 * std::sin(a)),
                  Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()))});
    if (i >= 100 && i < 200) continue;  // tracking lost for 3.3 s
    Pose p = gt.back();
    p.p += Eigen::Vector3d(0.05 * std::sin(0.1 * i), 0.02, -0.03 * std::cos(0.2 * i));
    est.push_back(p);
  }
  WriteTum(dir / "gt.txt", gt);
  WriteTum(dir / "est.txt", est);
  const std::string name = "a_method_with_a_rather_long_descriptive_name_from_the_paper_v2";
  std::string log;
  ASSERT_EQ(EvalAte("--gt " + (dir / "gt.txt").string() + " --est " + (dir / "est.txt").string() + " " +
                    (dir / "gt.txt").string() + " --names " + name + " gt_copy --align se3 --out " +
                    (dir / "a").string(),
                &log),
            0)
      << log;
  const fs::path plots = dir / "a" / "plots";
  for (const char* f : {"top_view.svg", "top_view_ate.svg", "ate_over_time.svg", "rpe_over_time.svg",
                        "rotation_error_over_time.svg", "xyz_over_time.svg", "rpy_over_time.svg",
                        "relative_error_boxplot.svg"})
    ASSERT_TRUE(fs::exists(plots / f)) << f;
  // Legends: the long name is inside the viewBox; one colour per method in every plot.
  std::string color;
  for (const char* f : {"top_view.svg", "ate_over_time.svg", "relative_error_boxplot.svg", "rpe_over_time.svg"}) {
    const std::string svg = ReadText(plots / f);
    const LegendHit h = FindLegend(svg, name);
    ASSERT_TRUE(h.found) << f;
    EXPECT_LE(h.x + 7.2 * static_cast<double>(name.size()), ViewBoxWidth(svg)) << f;
    if (color.empty()) color = h.stroke;
    EXPECT_EQ(h.stroke, color) << f;
    EXPECT_NE(FindLegend(svg, "gt_copy").stroke, color) << f;
  }
  // The top view shows the plane of largest extent: x-z.
  const std::string top = ReadText(plots / "top_view.svg");
  EXPECT_NE(top.find("Top view (x-z)"), std::string::npos);
  EXPECT_NE(top.find(">z [m]</text>"), std::string::npos);
  // ATE over time: broken at the gap (two solid polylines for the estimate), mean and median lines.
  const std::string ate = ReadText(plots / "ate_over_time.svg");
  EXPECT_EQ(Count(ate, "<polyline fill=\"none\" stroke=\"" + color + "\" stroke-width=\"1.5\" points="), 2u) << ate;
  EXPECT_NE(ate.find(">" + name + " mean "), std::string::npos);
  EXPECT_NE(ate.find(">" + name + " median "), std::string::npos);
  EXPECT_NE(ate.find("stroke=\"" + color + "\" stroke-width=\"1.5\" stroke-dasharray=\"6,3\""), std::string::npos);
  // RPE: the delta in the axis label; xyz/rpy: three stacked charts.
  EXPECT_NE(ReadText(plots / "rpe_over_time.svg").find("error [m / 1 f]"), std::string::npos);
  const std::string xyz = ReadText(plots / "xyz_over_time.svg");
  EXPECT_EQ(Count(xyz, "<svg"), 4u);
  EXPECT_NE(xyz.find(">z [m]</text>"), std::string::npos);
  EXPECT_NE(ReadText(plots / "rpy_over_time.svg").find(">yaw [deg]</text>"), std::string::npos);
  // The first estimate coloured by its ATE: one segment per consecutive pair, none across the gap.
  const std::string colored = ReadText(plots / "top_view_ate.svg");
  EXPECT_NE(colored.find("coloured by ATE"), std::string::npos);
  EXPECT_EQ(Count(colored, "\" stroke-width=\"2\"/>"), 198u);
  // --plot_plane chooses the plane.
  ASSERT_EQ(EvalAte("--gt " + (dir / "gt.txt").string() + " --est " + (dir / "est.txt").string() +
                    " --plot_plane xy --out " + (dir / "b").string(),
                &log),
            0)
      << log;
  EXPECT_NE(ReadText(dir / "b" / "plots" / "top_view.svg").find("Top view (x-y)"), std::string::npos);
}

// ------------------------------------------------------------------------------------------
// Item 9 of issue 15: trajectories without ground truth, like evo_traj (docs/tools/eval_ate.md,
// "Trajectories without ground truth"): eval_ate --est A B --names ... --out DIR.

TEST(EvalAteTrajectories, WithoutGtPlotsAndSummarizesEveryTrajectory) {
  const fs::path dir = ScratchDir();
  // "loop": a circle of radius 10 m in x-z (y vertical, as KITTI), 300 poses at 30 Hz.
  // "line": 2 m/s along x at 10 Hz with 2 s missing (a gap the plots do not draw across).
  std::vector<Pose> loop, line;
  double loop_length = 0;
  for (int i = 0; i < 300; ++i) {
    const double a = 2 * M_PI * i / 300.0;
    loop.push_back({Stamp(i), Eigen::Vector3d(10 * std::cos(a), 0.1 * std::sin(2 * a), 10 * std::sin(a)),
                    Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()))});
    if (i > 0) loop_length += (loop[i].p - loop[i - 1].p).norm();
  }
  for (int i = 0; i < 60; ++i) {
    if (i >= 20 && i < 40) continue;
    line.push_back({Stamp(i, 10.0), Eigen::Vector3d(0.2 * i, 1, 0)});
  }
  WriteTum(dir / "loop.txt", loop);
  WriteTum(dir / "line.txt", line);
  std::string log;
  ASSERT_EQ(EvalAte("--est " + (dir / "loop.txt").string() + " " + (dir / "line.txt").string() +
                        " --names loop line --out " + (dir / "t").string(),
                    &log),
            0)
      << log;
  EXPECT_NE(log.find("loop: 300 poses"), std::string::npos) << log;
  const json j = ReadJson(dir / "t" / "trajectories.json");
  ASSERT_EQ(j["trajectories"].size(), 2u) << j;
  const json& a = j["trajectories"][0];
  EXPECT_EQ(a["name"], "loop");
  EXPECT_EQ(a["poses"], 300);
  EXPECT_NEAR(a["duration_s"].get<double>(), 299 / 30.0, 1e-6);
  EXPECT_NEAR(a["path_length_m"].get<double>(), loop_length, 1e-6);
  EXPECT_NEAR(a["mean_speed_m_s"].get<double>(), loop_length / (299 / 30.0), 1e-6);
  const json& b = j["trajectories"][1];
  EXPECT_EQ(b["poses"], 40);
  EXPECT_NEAR(b["duration_s"].get<double>(), 5.9, 1e-6);
  EXPECT_NEAR(b["path_length_m"].get<double>(), 11.8, 1e-9);
  EXPECT_NEAR(b["mean_speed_m_s"].get<double>(), 2.0, 1e-6);
  EXPECT_NEAR(b["max_speed_m_s"].get<double>(), 2.0, 1e-6);
  EXPECT_NEAR(b["end_position"][0].get<double>(), 11.8, 1e-9);
  // The table names every trajectory; nothing of an evaluation is written.
  const std::string md = ReadText(dir / "t" / "trajectories.md");
  EXPECT_NE(md.find("path_length_m"), std::string::npos) << md;
  EXPECT_NE(md.find("| line "), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(dir / "t" / "trajectories.csv"));
  EXPECT_FALSE(fs::exists(dir / "t" / "results.json"));
  EXPECT_FALSE(fs::exists(dir / "t" / "alignment.txt"));
  // Plots: the top view in the plane of the first trajectory's largest extent, one colour per
  // trajectory in every plot, the line broken at its gap.
  const fs::path plots = dir / "t" / "plots";
  const std::string top = ReadText(plots / "top_view.svg");
  EXPECT_NE(top.find("Top view (x-z)"), std::string::npos) << top;
  const std::string xyz = ReadText(plots / "xyz_over_time.svg");
  EXPECT_EQ(Count(xyz, "<svg"), 4u);
  EXPECT_NE(ReadText(plots / "rpy_over_time.svg").find(">yaw [deg]</text>"), std::string::npos);
  const std::string loop_color = FindLegend(top, "loop").stroke, line_color = FindLegend(top, "line").stroke;
  ASSERT_FALSE(loop_color.empty());
  EXPECT_NE(loop_color, line_color);
  EXPECT_EQ(FindLegend(xyz, "loop").stroke, loop_color);
  EXPECT_EQ(FindLegend(xyz, "line").stroke, line_color);
  EXPECT_EQ(Count(top, "<polyline fill=\"none\" stroke=\"" + line_color + "\" stroke-width=\"1.5\" points="), 2u)
      << top;
  // --plot_plane as with a GT; --runs still needs one.
  ASSERT_EQ(EvalAte("--est " + (dir / "loop.txt").string() + " --plot_plane xy --out " + (dir / "u").string(), &log),
            0)
      << log;
  EXPECT_NE(ReadText(dir / "u" / "plots" / "top_view.svg").find("Top view (x-y)"), std::string::npos);
  EXPECT_EQ(EvalAte("--runs " + (dir / "loop.txt").string() + " --out " + (dir / "v").string(), &log), 2) << log;
  EXPECT_NE(log.find("--runs needs --gt"), std::string::npos) << log;
}

// ------------------------------------------------------------------------------------------
// Item 10 of issue 15: --compare draws its table: ATE and rotation RMSE bars per sequence and a
// boxplot per method over the sequences, each method in the colour it has in eval_ate's plots.

// The height of the <rect> bars of one fill colour, in document order.
std::vector<double> BarHeights(const std::string& svg, const std::string& color) {
  std::vector<double> h;
  const std::string key = "\" fill=\"" + color + "\" stroke=\"" + color + "\"/>";
  for (size_t p = svg.find(key); p != std::string::npos; p = svg.find(key, p + 1)) {
    const size_t a = svg.rfind("height=\"", p);
    h.push_back(std::stod(svg.substr(a + 8)));
  }
  return h;
}

TEST(EvalAteComparePlots, BarsAndBoxesPerMethodInTheMethodsColours) {
  const fs::path dir = ScratchDir();
  // Two sequences; "good" is off by 1 cm, "poor" by 5 cm (an ATE of exactly that after origin).
  for (const std::string seq : {"seq_a", "seq_b"}) {
    fs::create_directories(dir / seq);
    std::vector<Pose> gt, good, poor;
    for (int i = 0; i < 120; ++i) {
      const double a = 2 * M_PI * i / 120.0 + (seq == "seq_b" ? 1.0 : 0.0);
      gt.push_back({Stamp(i), Eigen::Vector3d(3 * std::cos(a), 3 * std::sin(a), 0.1 * i / 120.0)});
      const Eigen::Vector3d off(std::cos(5 * a), std::sin(5 * a), 0);
      good.push_back({Stamp(i), gt.back().p + 0.01 * off});
      poor.push_back({Stamp(i), gt.back().p + 0.05 * off});
    }
    WriteTum(dir / seq / "gt.txt", gt);
    WriteTum(dir / seq / "good.txt", good);
    WriteTum(dir / seq / "poor.txt", poor);
    std::string log;
    ASSERT_EQ(EvalAte("--gt " + (dir / seq / "gt.txt").string() + " --est " + (dir / seq / "good.txt").string() + " " +
                          (dir / seq / "poor.txt").string() + " --names good poor --sequence " + seq +
                          " --align none --out " + (dir / ("ate_" + seq)).string(),
                      &log),
              0)
        << log;
  }
  // docs/tools/eval_ate.md: eval_ate --compare A B --out DIR
  std::string log;
  ASSERT_EQ(EvalAte("--compare " + (dir / "ate_seq_a").string() + " " + (dir / "ate_seq_b").string() + " --out " +
                        (dir / "cmp").string(),
                    &log),
            0)
      << log;
  const fs::path plots = dir / "cmp" / "plots";
  const std::string bars = ReadText(plots / "compare_ate_rmse.svg");
  const std::string top = ReadText(dir / "ate_seq_a" / "plots" / "top_view.svg");
  const std::string good = FindLegend(top, "good").stroke, poor = FindLegend(top, "poor").stroke;
  ASSERT_FALSE(good.empty());
  EXPECT_EQ(FindLegend(bars, "good").stroke, good);
  EXPECT_EQ(FindLegend(bars, "poor").stroke, poor);
  EXPECT_NE(bars.find(">seq_a</text>"), std::string::npos);
  EXPECT_NE(bars.find(">seq_b</text>"), std::string::npos);
  // One bar per method and sequence; 5 cm is five times 1 cm.
  const std::vector<double> hg = BarHeights(bars, good), hp = BarHeights(bars, poor);
  ASSERT_EQ(hg.size(), 2u) << bars;
  ASSERT_EQ(hp.size(), 2u) << bars;
  for (size_t k = 0; k < 2; ++k) EXPECT_NEAR(hp[k] / hg[k], 5.0, 0.05) << k;
  EXPECT_EQ(FindLegend(ReadText(plots / "compare_rotation_rmse.svg"), "poor").stroke, poor);
  const std::string box = ReadText(plots / "compare_ate_rmse_boxplot.svg");
  EXPECT_EQ(FindLegend(box, "good").stroke, good);
  EXPECT_NE(box.find(">2 sequences</text>"), std::string::npos) << box;
}

// issue 21 item 4 / docs/tools/eval_ate.md: --compare ... --baseline compare_table.json --max_regression PCT.
TEST(EvalAteRegressionGate, FailsNamingTheRegressedMethodSequenceAndMetricAndPassesOnTheBaseline) {
  const fs::path dir = ScratchDir();
  std::vector<Pose> gt, good, poor, worse_good;
  for (int i = 0; i < 120; ++i) {
    const double a = 2 * M_PI * i / 120.0;
    gt.push_back({Stamp(i), Eigen::Vector3d(3 * std::cos(a), 3 * std::sin(a), 0.1 * i / 120.0)});
    const Eigen::Vector3d off(std::cos(5 * a), std::sin(5 * a), 0);
    good.push_back({Stamp(i), gt.back().p + 0.01 * off});
    poor.push_back({Stamp(i), gt.back().p + 0.05 * off});
    worse_good.push_back({Stamp(i), gt.back().p + 0.015 * off});  // "good" 50 % worse
  }
  WriteTum(dir / "gt.txt", gt);
  WriteTum(dir / "good.txt", good);
  WriteTum(dir / "poor.txt", poor);
  WriteTum(dir / "good_now.txt", worse_good);
  std::string log;
  auto evaluate = [&](const std::string& good_file, const std::string& out) {
    return EvalAte("--gt " + (dir / "gt.txt").string() + " --est " + (dir / good_file).string() + " " +
                       (dir / "poor.txt").string() + " --names good poor --sequence seq_a --align none --out " +
                       (dir / out).string(),
                   &log);
  };
  ASSERT_EQ(evaluate("good.txt", "ate_base"), 0) << log;
  ASSERT_EQ(evaluate("good_now.txt", "ate_now"), 0) << log;
  ASSERT_EQ(EvalAte("--compare " + (dir / "ate_base").string() + " --out " + (dir / "base").string(), &log), 0) << log;
  const std::string baseline = (dir / "base" / "compare_table.json").string();

  // The baseline's own results pass, and run.json says so.
  ASSERT_EQ(EvalAte("--compare " + (dir / "ate_base").string() + " --baseline " + baseline + " --out " +
                        (dir / "same").string(),
                    &log),
            0)
      << log;
  const json same = json::parse(ReadText(dir / "same" / "run.json"));
  EXPECT_TRUE(same.at("results").at("gate").at("passed").get<bool>());
  EXPECT_EQ(same.at("results").at("gate").at("rows_compared"), 2);

  // "good" 50 % worse on seq_a: exit 4, one line naming method, sequence and metric; "poor" unchanged.
  const fs::path now = dir / "now";
  EXPECT_EQ(EvalAte("--compare " + (dir / "ate_now").string() + " --baseline " + baseline + " --out " + now.string(),
                    &log),
            4)
      << log;
  EXPECT_NE(log.find("eval_ate: regression: method=good, sequence=seq_a, align=none: ate_rmse_m"), std::string::npos)
      << log;
  EXPECT_EQ(log.find("method=poor"), std::string::npos) << log;
  EXPECT_NE(log.find("(+50.0 % worse, allowed 10.0 %)"), std::string::npos) << log;
  // The comparison is complete and the verdict is in regression_table.json.
  EXPECT_TRUE(fs::exists(now / "compare_table.json"));
  const json verdict = json::parse(ReadText(now / "regression_table.json"));
  ASSERT_FALSE(verdict.at("rows").empty());
  EXPECT_EQ(verdict.at("rows").at(0).at("verdict"), "regressed");
  EXPECT_EQ(verdict.at("rows").at(0).at("metric"), "ate_rmse_m");
  EXPECT_FALSE(json::parse(ReadText(now / "run.json")).at("results").at("gate").at("passed").get<bool>());

  // A looser bound lets the same change pass.
  EXPECT_EQ(EvalAte("--compare " + (dir / "ate_now").string() + " --baseline " + baseline +
                        " --max_regression 60 --out " + (dir / "loose").string(),
                    &log),
            0)
      << log;

  // A method of the baseline that is missing now fails the gate too.
  ASSERT_EQ(EvalAte("--gt " + (dir / "gt.txt").string() + " --est " + (dir / "good.txt").string() +
                        " --names good --sequence seq_a --align none --out " + (dir / "ate_one").string(),
                    &log),
            0)
      << log;
  EXPECT_EQ(EvalAte("--compare " + (dir / "ate_one").string() + " --baseline " + baseline + " --out " +
                        (dir / "one").string(),
                    &log),
            4)
      << log;
  EXPECT_NE(log.find("method=poor, sequence=seq_a, align=none: in the baseline, missing from the new results"),
            std::string::npos)
      << log;

  // Bad input: no baseline file (exit 2, --out not created), --baseline without --compare, a negative bound.
  EXPECT_EQ(EvalAte("--compare " + (dir / "ate_base").string() + " --baseline " + (dir / "nope.json").string() +
                        " --out " + (dir / "bad").string(),
                    &log),
            2)
      << log;
  EXPECT_NE(log.find("nope.json"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  EXPECT_EQ(EvalAte("--gt " + (dir / "gt.txt").string() + " --est " + (dir / "good.txt").string() + " --baseline " +
                        baseline + " --out " + (dir / "bad2").string(),
                    &log),
            2)
      << log;
  EXPECT_EQ(EvalAte("--compare " + (dir / "ate_base").string() + " --baseline " + baseline +
                        " --max_regression -5 --out " + (dir / "bad3").string(),
                    &log),
            2)
      << log;
  EXPECT_NE(log.find("--max_regression"), std::string::npos) << log;
}

}  // namespace
}  // namespace semslam
