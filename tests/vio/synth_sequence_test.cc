// Must-show accuracy on the project's own synthetic indoor sequences (libs/synth, exact GT):
// 600 frames, noise-free and with the synth depth noise model, ATE RMSE after SE(3) alignment
// through the eval library. 320x240 to fit the test budget: rendering the two 600-frame sequences
// at the synth default 640x480 alone takes ~2.5 min on this machine. The 640x480 case is measured
// in docs/tools/vio_run.md (seed 1: 0.36 cm noise-free, 1.55 cm with depth noise).
#include <gtest/gtest.h>

#include "semslam/eval/alignment.h"
#include "semslam/eval/trajectory_metrics.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/synth/synth.h"
#include "semslam/vio/vio_run.h"
#include "test_paths.h"

namespace semslam::vio {
namespace {

double RunAndScore(bool depth_noise) {
  const auto dir = semslam::testing::ScratchDir();
  synth::SynthOptions so;
  so.out_dir = dir / "seq";
  so.frames = 600;
  so.seed = 1;
  so.width = 320;
  so.height = 240;
  so.depth_noise.enabled = depth_noise;
  auto synth_summary = synth::RunSynth(so);
  EXPECT_TRUE(synth_summary.ok()) << synth_summary.status().ToString();
  if (!synth_summary.ok()) return 1e9;
  VioRunOptions vo;
  vo.dataset = so.out_dir;
  vo.out_dir = dir / "vio";
  auto summary = RunVio(vo);
  EXPECT_TRUE(summary.ok()) << summary.status().ToString();
  if (!summary.ok()) return 1e9;
  EXPECT_EQ(summary->frames, 600u);
  EXPECT_EQ(summary->lost_frames, 0u);
  auto est = io::ReadTrajectory(vo.out_dir / "trajectory.txt");
  auto gt = io::ReadTrajectory(so.out_dir / "groundtruth.txt");
  EXPECT_TRUE(est.ok() && gt.ok());
  if (!est.ok() || !gt.ok()) return 1e9;
  EXPECT_EQ(est->size(), gt->size());
  EXPECT_EQ(est->stamps(), gt->stamps());
  eval::AlignmentOptions ao;
  ao.method = eval::AlignmentMethod::kSe3;
  auto al = eval::AlignTrajectories(gt->poses(), est->poses(), gt->stamps(), ao);
  EXPECT_TRUE(al.ok());
  if (!al.ok()) return 1e9;
  const double ate =
      eval::ComputeAte(gt->poses(), eval::ApplyAlignment(al->gt_from_est, est->poses())).translation_m.rmse;
  std::printf("synth indoor 600 frames 320x240 %s: ATE RMSE %.4f m (path %.2f m)\n",
              depth_noise ? "with depth noise" : "noise-free", ate, synth_summary->path_length_m);
  return ate;
}

// Noise-free depth: vio_run's depth_noise_source "auto" uses the noise-free depth model on this
// dataset (its semslam_synth.json declares depth_noise disabled); measured 0.71 cm (seed 1) and
// 0.74 cm (seed 2) at 320x240, against 1.11 / 1.06 cm with the sensor-like model. With depth
// noise: 1.48 cm (seed 1). These figures are odometry alone; the run uses the default loop closure
// (the 600 frames are about two laps of the room): with depth noise 0.81 cm (seed 1, 2026-12-25).
TEST(VioSynth, NoiseFreeBelowOneCentimetre) { EXPECT_LT(RunAndScore(false), 0.01); }

TEST(VioSynth, DepthNoiseBelowTwoCentimetres) { EXPECT_LT(RunAndScore(true), 0.02); }

}  // namespace
}  // namespace semslam::vio
