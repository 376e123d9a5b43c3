// eval_ate on the real evo test pairs equals TUM's evaluate_ate.py (SE(3)) and evo's Umeyama
// (Sim(3)). The expected numbers come from an independent Python/numpy re-implementation of
// associate.py + evaluate_ate.py's align + evo's umeyama_alignment, run once:
//
//   /usr/bin/python3 tests/eval_trajectory/tum_reference.py /work/shared/data/trajectories/evo_test_data
//
// (numpy 1.24.2, Debian 12; output pasted below with 12 decimals). The reference keeps the last
// line of a duplicated stamp as associate.py's dict does, so the two files with duplicated stamps
// (fr2_desk_groundtruth.txt, V102.txt) are evaluated with --duplicate_stamps last. KITTI has no
// stamps in the pose files: both sides use KITTI_00_gt_times.txt, so poses pair by index.
#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using semslam::testing::BinDir;
using semslam::testing::RunCommand;
using semslam::testing::ScratchDir;
using semslam::testing::SharedDataDir;

struct Reference {
  std::string name;
  std::string args;  // relative to evo_test_data
  size_t pairs;
  double rmse, mean, median, std, min, max, scale;
};

// Verbatim from tum_reference.py's output.
const std::vector<Reference> kReferences = {
    {"fr1_xyz_rgbdslam_se3", "--gt freiburg1_xyz-groundtruth.txt --est freiburg1_xyz-rgbdslam.txt --align se3", 786,
     0.013473467770, 0.012029476392, 0.011175751133, 0.006068445557, 0.000938702721, 0.034727201681, 1.0},
    {"fr1_xyz_rgbdslam_sim3", "--gt freiburg1_xyz-groundtruth.txt --est freiburg1_xyz-rgbdslam.txt --align sim3", 786,
     0.013394054874, 0.011992930139, 0.011124554625, 0.005964086909, 0.000720569446, 0.034809962780, 1.007923666215},
    {"fr1_xyz_orb_kf_mono_sim3", "--gt freiburg1_xyz-groundtruth.txt --est freiburg1_xyz-ORB_kf_mono.txt --align sim3",
     32, 0.009754581899, 0.008218698589, 0.007909070260, 0.005254032882, 0.001876848097, 0.027924001734,
     1.105622363737},
    {"fr2_desk_orb_se3", "--gt fr2_desk_groundtruth.txt --est fr2_desk_ORB.txt --align se3 --duplicate_stamps last",
     2223, 0.008143967170, 0.007514459233, 0.007431565111, 0.003139602473, 0.000332183880, 0.024328989379, 1.0},
    {"fr2_desk_orb_kf_mono_sim3",
     "--gt fr2_desk_groundtruth.txt --est fr2_desk_ORB_kf_mono.txt --align sim3 --duplicate_stamps last", 122,
     0.007899783266, 0.007251459517, 0.007146047753, 0.003134152282, 0.001197309196, 0.015766449931, 2.228343750864},
    {"v102_se3", "--gt V102_groundtruth.csv --est V102.txt --align se3 --duplicate_stamps last", 794, 0.091685708231,
     0.081470128305, 0.077796208505, 0.042058141753, 0.002807666267, 0.256104010047, 1.0},
    {"v102_sim3", "--gt V102_groundtruth.csv --est V102.txt --align sim3 --duplicate_stamps last", 794, 0.083776516516,
     0.074788933891, 0.071883958839, 0.037750762734, 0.007141718242, 0.226926657252, 0.979706021919},
    {"kitti00_orb_se3",
     "--gt KITTI_00_gt.txt --gt_times KITTI_00_gt_times.txt --est KITTI_00_ORB.txt --est_times KITTI_00_gt_times.txt "
     "--align se3",
     4541, 1.303449714565, 1.156997128539, 1.065624769556, 0.600282269397, 0.069313220215, 3.587949120679, 1.0},
    {"kitti00_orb_sim3",
     "--gt KITTI_00_gt.txt --gt_times KITTI_00_gt_times.txt --est KITTI_00_ORB.txt --est_times KITTI_00_gt_times.txt "
     "--align sim3",
     4541, 0.937709073611, 0.872692631969, 0.844691013486, 0.343082900827, 0.179514666880, 2.693499863613,
     1.004698076453},
    {"kitti00_sptam_se3",
     "--gt KITTI_00_gt.txt --gt_times KITTI_00_gt_times.txt --est KITTI_00_SPTAM.txt --est_times "
     "KITTI_00_gt_times.txt --align se3",
     4541, 3.738487907583, 3.490976633085, 3.642584641743, 1.337674841805, 0.694787347406, 7.768977406571, 1.0},
};

std::string Prefixed(const std::string& args, const fs::path& dir) {
  // Every token after --gt/--est/--gt_times/--est_times is a file in dir.
  std::string out, token, prev;
  std::istringstream in(args);
  while (in >> token) {
    if (prev == "--gt" || prev == "--est" || prev == "--gt_times" || prev == "--est_times")
      token = (dir / token).string();
    out += token + " ";
    prev = token;
  }
  return out;
}

TEST(TumEquality, EvaluateAteNumbersOnTheEvoTestData) {
  const fs::path data = SharedDataDir() / "trajectories/evo_test_data";
  SEMSLAM_REQUIRE_PATH(data / "fr2_desk_groundtruth.txt");
  const fs::path scratch = ScratchDir();
  for (const auto& r : kReferences) {
    const fs::path out = scratch / r.name;
    std::string log;
    const int rc = RunCommand((BinDir() / "eval_ate").string() + " " + Prefixed(r.args, data) +
                                  " --max_diff 0.02 --no_plots --quiet --out " + out.string(),
                              &log);
    ASSERT_EQ(rc, 0) << r.name << ": " << log;
    std::ifstream f(out / "results.json");
    const auto j = nlohmann::json::parse(f);
    EXPECT_EQ(j["ate"]["pairs"].get<size_t>(), r.pairs) << r.name;
    // The reference prints 12 decimals; equality is asked to 1e-6 m / 1e-6 in scale.
    EXPECT_NEAR(j["ate"]["rmse"].get<double>(), r.rmse, 1e-9) << r.name;
    EXPECT_NEAR(j["ate"]["mean"].get<double>(), r.mean, 1e-9) << r.name;
    EXPECT_NEAR(j["ate"]["median"].get<double>(), r.median, 1e-9) << r.name;
    EXPECT_NEAR(j["ate"]["std"].get<double>(), r.std, 1e-9) << r.name;
    EXPECT_NEAR(j["ate"]["min"].get<double>(), r.min, 1e-9) << r.name;
    EXPECT_NEAR(j["ate"]["max"].get<double>(), r.max, 1e-9) << r.name;
    EXPECT_NEAR(j["scale"].get<double>(), r.scale, 1e-9) << r.name;
  }
}

TEST(TumEquality, DuplicatedGtStampKeepsTheLastLineWithAWarningByDefault) {
  const fs::path data = SharedDataDir() / "trajectories/evo_test_data";
  SEMSLAM_REQUIRE_PATH(data / "fr2_desk_groundtruth.txt");
  // Default: TUM semantics (the later line of a repeated stamp wins), reported as a warning.
  const fs::path out = ScratchDir() / "out";
  std::string log;
  int rc = RunCommand((BinDir() / "eval_ate").string() + " --gt " + (data / "fr2_desk_groundtruth.txt").string() +
                          " --est " + (data / "fr2_desk_ORB.txt").string() + " --align se3 --max_diff 0.02 --no_plots --out " + out.string(),
                      &log);
  ASSERT_EQ(rc, 0) << log;
  EXPECT_NE(log.find("fr2_desk_groundtruth.txt:10863: duplicated stamp"), std::string::npos) << log;
  std::ifstream f(out / "results.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["ate"]["pairs"].get<int>(), 2223);
  EXPECT_NEAR(j["ate"]["rmse"].get<double>(), 0.008143967170, 1e-9);
  // Strict mode refuses the file: exit 2, file:line named, nothing written.
  const fs::path strict = ScratchDir() / "strict";
  rc = RunCommand((BinDir() / "eval_ate").string() + " --gt " + (data / "fr2_desk_groundtruth.txt").string() +
                      " --est " + (data / "fr2_desk_ORB.txt").string() + " --duplicate_stamps error --out " +
                      strict.string(),
                  &log);
  EXPECT_EQ(rc, 2) << log;
  EXPECT_NE(log.find("fr2_desk_groundtruth.txt:10863: duplicated stamp"), std::string::npos) << log;
  EXPECT_NE(log.find("--duplicate_stamps last"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(strict / "results.json"));
}

// Issue 15 item 8: a EuRoC folder as --gt gives the colour camera's poses; a body-frame (IMU)
// estimate of it has a constant ~90 deg rotation error. eval_ate names the GT's frame, warns about
// the offset, and --gt_frame body gives the body GT.
TEST(EurocFrames, DatasetFolderGtNamesItsFrameAndBodyEstimatesGetAWarning) {
  const fs::path seq = SharedDataDir() / "euroc_v1_01_micro";
  SEMSLAM_REQUIRE_PATH(seq / "groundtruth_open_vins" / "V1_01_easy.txt");
  const fs::path scratch = ScratchDir();
  const std::string base = (BinDir() / "eval_ate").string() + " --gt " + seq.string() + " --est " +
                           (seq / "groundtruth_open_vins" / "V1_01_easy.txt").string() + " --align se3 --no_plots";
  std::string log;
  ASSERT_EQ(RunCommand(base + " --out " + (scratch / "camera").string(), &log), 0) << log;
  EXPECT_NE(log.find("ground truth in the colour camera's frame"), std::string::npos) << log;
  EXPECT_NE(log.find("constant rotation offset"), std::string::npos) << log;
  std::ifstream f(scratch / "camera" / "results.json");
  const auto cam = nlohmann::json::parse(f);
  EXPECT_EQ(cam["gt"]["frame"], "camera");
  EXPECT_EQ(cam["sequence"], "euroc_v1_01_micro");
  EXPECT_GT(cam["ate_rotation_deg"]["median"].get<double>(), 80.0);
  ASSERT_EQ(RunCommand(base + " --gt_frame body --out " + (scratch / "body").string(), &log), 0) << log;
  EXPECT_EQ(log.find("constant rotation offset"), std::string::npos) << log;
  std::ifstream g(scratch / "body" / "results.json");
  const auto body = nlohmann::json::parse(g);
  EXPECT_EQ(body["gt"]["frame"], "body");
  EXPECT_LT(body["ate_rotation_deg"]["rmse"].get<double>(), 0.01);
  EXPECT_LT(body["ate"]["rmse"].get<double>(), 1e-4);
}

// Issue 15 item 7: KITTI's rotation error in the tables per 100 m (0.0025 deg/m printed with 4
// decimals lost its digits).
TEST(TumEquality, KittiRotationErrorIsTabulatedPer100m) {
  const fs::path data = SharedDataDir() / "trajectories/evo_test_data";
  SEMSLAM_REQUIRE_PATH(data / "KITTI_00_ORB.txt");
  const fs::path out = ScratchDir() / "kitti";
  std::string log;
  ASSERT_EQ(RunCommand((BinDir() / "eval_ate").string() + " " +
                           Prefixed("--gt KITTI_00_gt.txt --gt_times KITTI_00_gt_times.txt --est KITTI_00_ORB.txt "
                                    "--est_times KITTI_00_gt_times.txt --align se3",
                                    data) +
                           " --no_plots --quiet --out " + out.string(),
                       &log),
            0)
      << log;
  std::ifstream f(out / "results.json");
  const auto j = nlohmann::json::parse(f);
  const double per100 = j["kitti"]["r_err_deg_per_100m"].get<double>();
  EXPECT_GT(per100, 0.01);
  std::ifstream m(out / "results.md");
  std::stringstream md;
  md << m.rdbuf();
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4f", per100);
  EXPECT_NE(md.str().find("kitti_r_err_deg_per_100m"), std::string::npos) << md.str();
  EXPECT_NE(md.str().find(buf), std::string::npos) << buf << "\n" << md.str();
}

}  // namespace
}  // namespace semslam
