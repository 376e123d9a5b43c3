// Visual-inertial odometry (vio_run --imu on) against visual odometry (--imu off) on one short
// sequence of the project's generator (libs/synth: RGB-D + 200 Hz IMU with noise and biases,
// handheld, 160x120 to fit the test budget): VIO is no worse than VO; then the same sequence with
// a dark stretch (0.5 s of black colour images, depth unchanged) after the IMU initialization:
// VO loses those frames, VIO poses every frame by the IMU and continues in the same world frame.
// Measured (seeds 1 / 2 / 3, ATE RMSE after SE(3) alignment, trajectory.txt): VO 1.07 / 2.15 / 3.18 cm,
// VIO 0.91 / 1.83 / 0.47 cm; dark stretch: VO 3.83 / 5.96 / 5.65 cm with 15 frames lost, VIO 0.84 /
// 2.46 / 0.34 cm with none lost. ~4 s CPU in Release (every frame is a keyframe at 160x120: fewer
// than 50 landmarks tracked).
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "semslam/eval/alignment.h"
#include "semslam/eval/trajectory_metrics.h"
#include "semslam/io/image_io.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/synth/synth.h"
#include "semslam/vio/vio_run.h"
#include "test_paths.h"

namespace semslam::vio {
namespace {

constexpr int kFrames = 90;  // 3 s at 30 Hz
constexpr int kDarkFirst = 45, kDarkLast = 59;  // 0.5 s, 1.5-2 s

struct InertialRun {
  VioSummary summary;
  double ate_m = 1e9;
};

double AteOf(const std::filesystem::path& estimate, const std::filesystem::path& gt_path) {
  auto est = io::ReadTrajectory(estimate);
  auto gt = io::ReadTrajectory(gt_path);
  EXPECT_TRUE(est.ok() && gt.ok());
  if (!est.ok() || !gt.ok()) return 1e9;
  EXPECT_EQ(est->stamps(), gt->stamps());
  eval::AlignmentOptions ao;
  ao.method = eval::AlignmentMethod::kSe3;
  auto al = eval::AlignTrajectories(gt->poses(), est->poses(), gt->stamps(), ao);
  EXPECT_TRUE(al.ok());
  if (!al.ok()) return 1e9;
  return eval::ComputeAte(gt->poses(), eval::ApplyAlignment(al->gt_from_est, est->poses())).translation_m.rmse;
}

InertialRun RunOdometry(const std::filesystem::path& dataset, const std::filesystem::path& out, const std::string& imu) {
  VioRunOptions vo;
  vo.dataset = dataset;
  vo.out_dir = out;
  vo.imu = imu;
  InertialRun run;
  auto summary = RunVio(vo);
  EXPECT_TRUE(summary.ok()) << summary.status().ToString();
  if (!summary.ok()) return run;
  run.summary = *summary;
  EXPECT_EQ(summary->frames, static_cast<size_t>(kFrames));
  EXPECT_TRUE(std::filesystem::exists(out / "odometry.txt"));
  run.ate_m = AteOf(out / "trajectory.txt", dataset / "groundtruth.txt");
  std::printf("imu %s: ATE RMSE %.4f m, causal %.4f m, lost %zu, inertial %zu, imu initialized %d at %.2f s\n",
              imu.c_str(), run.ate_m, AteOf(out / "odometry.txt", dataset / "groundtruth.txt"),
              summary->lost_frames, summary->inertial_frames, summary->imu_initialization.initialized ? 1 : 0,
              summary->imu_initialization_time_s);
  return run;
}

// Black colour images for frames [first, last] (rgb.txt order).
void Darken(const std::filesystem::path& dataset, int first, int last) {
  std::ifstream in(dataset / "rgb.txt");
  std::string line;
  int frame = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string t, name;
    ls >> t >> name;
    if (frame >= first && frame <= last) {
      auto image = io::ReadColorImage(dataset / name);
      ASSERT_TRUE(image.ok());
      ASSERT_TRUE(io::WriteColorImage(dataset / name, ColorImage(image->width(), image->height(), 3, 0)).ok());
    }
    ++frame;
  }
  ASSERT_EQ(frame, kFrames);
}

TEST(VioInertial, NoWorseThanVisualAndCarriesADarkStretch) {
  const auto dir = semslam::testing::ScratchDir();
  synth::SynthOptions so;
  so.out_dir = dir / "seq";
  so.frames = kFrames;
  so.seed = 1;
  so.width = 160;
  so.height = 120;
  auto synth_summary = synth::RunSynth(so);
  ASSERT_TRUE(synth_summary.ok()) << synth_summary.status().ToString();

  const InertialRun vo = RunOdometry(so.out_dir, dir / "vo", "off");
  const InertialRun vio = RunOdometry(so.out_dir, dir / "vio", "on");
  EXPECT_FALSE(vo.summary.imu_used);
  EXPECT_TRUE(vio.summary.imu_used);
  ASSERT_TRUE(vio.summary.imu_initialization.initialized) << vio.summary.imu_initialization.last_failure;
  // The initialization passes early enough for the dark stretch to come after it.
  EXPECT_LT(vio.summary.imu_initialization.frame_index, static_cast<size_t>(kDarkFirst - 10));
  EXPECT_EQ(vo.summary.lost_frames, 0u);
  EXPECT_EQ(vio.summary.lost_frames, 0u);
  EXPECT_LE(vio.ate_m, vo.ate_m);

  // A bad --imu value is an error naming the option.
  VioRunOptions bad;
  bad.dataset = so.out_dir;
  bad.out_dir = dir / "bad";
  bad.imu = "yes";
  const auto rejected = RunVio(bad);
  ASSERT_FALSE(rejected.ok());
  EXPECT_NE(rejected.status().message().find("--imu"), std::string::npos) << rejected.status().message();

  Darken(so.out_dir, kDarkFirst, kDarkLast);
  const InertialRun vo_dark = RunOdometry(so.out_dir, dir / "vo_dark", "off");
  const InertialRun vio_dark = RunOdometry(so.out_dir, dir / "vio_dark", "on");
  EXPECT_GE(vo_dark.summary.lost_frames, static_cast<size_t>(kDarkLast - kDarkFirst));  // VO fails there
  EXPECT_EQ(vio_dark.summary.lost_frames, 0u);  // every frame posed
  EXPECT_GE(vio_dark.summary.inertial_frames, static_cast<size_t>(kDarkLast - kDarkFirst + 1));
  EXPECT_EQ(vio_dark.summary.reinitializations, 0u);
  EXPECT_LT(vio_dark.ate_m, vo_dark.ate_m);
}

}  // namespace
}  // namespace semslam::vio
