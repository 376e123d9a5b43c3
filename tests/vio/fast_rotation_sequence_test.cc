// RGB-D odometry (no IMU) through a fast turn with motion blur (issue 16; TUM fr1/fr2 fast
// sequences as the model): the generator's handheld path with a 2.5 rad/s turn about the vertical
// over 1.5 s (ramps of 0.5 s, 2.5 rad in all), 10 ms motion blur, 160x120 to fit the test budget.
// With the tracker's rotation prior (small blurry image alignment, the default) every frame is
// tracked and the trajectory is within the success bound of the generator's exact poses;
// the run without the prior is printed beside it.
#include <gtest/gtest.h>

#include "semslam/eval/alignment.h"
#include "semslam/eval/trajectory_metrics.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/synth/synth.h"
#include "semslam/vio/vio_run.h"
#include "test_paths.h"

namespace semslam::vio {
namespace {

constexpr int kFastRotationFrames = 75;  // 2.5 s at 30 Hz

struct FastRotationRun {
  VioSummary summary;
  double ate_m = 1e9, rotation_deg = 1e9;
};

FastRotationRun RunFastRotation(const std::filesystem::path& dataset, const std::filesystem::path& out, bool prior) {
  VioRunOptions vo;
  vo.dataset = dataset;
  vo.out_dir = out;
  vo.imu = "off";
  vo.loop_closure = "off";
  vo.odometry.tracker.rotation_prior = prior;
  FastRotationRun run;
  auto summary = RunVio(vo);
  EXPECT_TRUE(summary.ok()) << summary.status().ToString();
  if (!summary.ok()) return run;
  run.summary = *summary;
  auto est = io::ReadTrajectory(out / "trajectory.txt");
  auto gt = io::ReadTrajectory(dataset / "groundtruth.txt");
  EXPECT_TRUE(est.ok() && gt.ok());
  if (!est.ok() || !gt.ok()) return run;
  EXPECT_EQ(est->stamps(), gt->stamps());
  eval::AlignmentOptions ao;
  ao.method = eval::AlignmentMethod::kSe3;
  auto al = eval::AlignTrajectories(gt->poses(), est->poses(), gt->stamps(), ao);
  EXPECT_TRUE(al.ok());
  if (!al.ok()) return run;
  const auto ate = eval::ComputeAte(gt->poses(), eval::ApplyAlignment(al->gt_from_est, est->poses()));
  run.ate_m = ate.translation_m.rmse;
  run.rotation_deg = ate.rotation_deg.rmse;
  std::printf("rotation prior %d: ATE RMSE %.4f m, rotation RMSE %.2f deg, lost %zu, reinitializations %zu\n",
              prior ? 1 : 0, run.ate_m, run.rotation_deg, summary->lost_frames, summary->reinitializations);
  return run;
}

TEST(VioFastRotation, TracksAFastBlurredTurnWithTheRotationPrior) {
  const auto dir = semslam::testing::ScratchDir();
  synth::SynthOptions so;
  so.out_dir = dir / "seq";
  so.frames = kFastRotationFrames;
  so.seed = 1;
  so.width = 160;
  so.height = 120;
  so.motion_blur = true;
  so.fast_rotation_start_s = 0.5;
  so.fast_rotation_duration_s = 1.5;
  so.fast_rotation_rate_rad_s = 2.5;
  auto synth_summary = synth::RunSynth(so);
  ASSERT_TRUE(synth_summary.ok()) << synth_summary.status().ToString();

  const FastRotationRun with = RunFastRotation(so.out_dir, dir / "prior", true);
  const FastRotationRun without = RunFastRotation(so.out_dir, dir / "no_prior", false);
  EXPECT_EQ(with.summary.frames, static_cast<size_t>(kFastRotationFrames));
  EXPECT_EQ(with.summary.lost_frames, 0u);
  EXPECT_EQ(with.summary.reinitializations, 0u);
  // Issue 16's success criterion (its benchmark table): every frame posed and ATE RMSE below 5 cm.
  // Measured (2026-12-25): with the prior 2.32 cm / 9.06 deg rotation RMSE, without 1.89 cm / 3.64 deg,
  // both without a lost frame: at 160 x 120 the prior does not help yet (docs/tools/vio_run.md,
  // "Fast rotation"; at 320 x 240 and 640 x 480 it does).
  EXPECT_LT(with.ate_m, 0.05);
  EXPECT_EQ(without.summary.frames, static_cast<size_t>(kFastRotationFrames));
}

}  // namespace
}  // namespace semslam::vio
