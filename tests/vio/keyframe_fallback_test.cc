// The odometry's frame-to-keyframe fallback before a re-initialization (issue 16,
// KeyframeFallbackOptions), on the ray-cast room with exact ground truth: a smooth hand-held path
// at 30 Hz whose camera turns suddenly by 30 deg about its vertical axis between two frames (a
// dropped chunk of frames during a fast turn), 320x240, 24 frames. The jump breaks the frame-to-frame KLT
// track (PnP fails). Without the fallback the odometry re-initializes; with it the frame is posed
// against the last keyframes by ORB + PnP RANSAC with depth and the run continues in the same world
// frame and window (state RECOVERED, no re-initialization), the whole trajectory within 1 cm of the
// truth.
#include <gtest/gtest.h>

#include "semslam/eval/alignment.h"
#include "semslam/eval/trajectory_metrics.h"
#include "semslam/vio/odometry.h"
#include "test_scene.h"

namespace semslam::vio {
namespace {

constexpr size_t kFallbackFrames = 24;
constexpr size_t kFallbackJumpFrame = 12;
constexpr double kFallbackJumpDeg = 30.0;

struct FallbackSequence {
  std::vector<GrayImage> gray;
  std::vector<DepthImage> depth;
  std::vector<Rigid3d> gt;
};

Camera FallbackCamera() { return Camera::Pinhole(320, 240, 260.0, 260.0, 159.5, 119.5); }

// The room's hand-held path; from kFallbackJumpFrame on the camera is turned by kFallbackJumpDeg
// about its own vertical axis.
const FallbackSequence& JumpSequence() {
  static const FallbackSequence s = [] {
    const testing::TestScene scene;
    const Camera cam = FallbackCamera();
    const Rigid3d turn(Eigen::Quaterniond(Eigen::AngleAxisd(kFallbackJumpDeg * M_PI / 180.0, Eigen::Vector3d::UnitY())),
                       Eigen::Vector3d::Zero());
    FallbackSequence out;
    for (size_t i = 0; i < kFallbackFrames; ++i) {
      Rigid3d pose = testing::TestTrajectoryPose(i);
      if (i >= kFallbackJumpFrame) pose = pose * turn;
      ColorImage rgb;
      DepthImage depth;
      scene.Render(cam, pose, &rgb, &depth);
      out.gray.push_back(ToGray(rgb));
      out.depth.push_back(depth);
      out.gt.push_back(pose);
    }
    return out;
  }();
  return s;
}

struct FallbackRun {
  std::vector<FrameResult> results;
  double ate_m = 1e9;
  size_t reinitialized = 0, recovered = 0, lost = 0;
};

FallbackRun RunJumpSequence(bool fallback) {
  const FallbackSequence& s = JumpSequence();
  OdometryOptions o;
  o.keyframe_fallback.enabled = fallback;
  RgbdOdometry odo(o, FallbackCamera());
  FallbackRun run;
  std::vector<int64_t> t;
  for (size_t i = 0; i < s.gray.size(); ++i) {
    t.push_back(static_cast<int64_t>(i) * 33333333);
    run.results.push_back(odo.Process(i, t.back(), s.gray[i], s.depth[i]));
    const TrackingState state = run.results.back().state;
    run.reinitialized += state == TrackingState::kReinitialized ? 1 : 0;
    run.recovered += state == TrackingState::kRecovered ? 1 : 0;
    run.lost += state == TrackingState::kLost ? 1 : 0;
  }
  const std::vector<Rigid3d> est = odo.FinalPoses();
  eval::AlignmentOptions ao;
  ao.method = eval::AlignmentMethod::kSe3;
  auto al = eval::AlignTrajectories(s.gt, est, t, ao);
  EXPECT_TRUE(al.ok()) << al.status().ToString();
  if (al.ok()) run.ate_m = eval::ComputeAte(s.gt, eval::ApplyAlignment(al->gt_from_est, est)).translation_m.rmse;
  std::printf("keyframe fallback %d: ATE RMSE %.4f m, reinitialized %zu, recovered %zu, lost %zu\n", fallback ? 1 : 0,
              run.ate_m, run.reinitialized, run.recovered, run.lost);
  return run;
}

TEST(VioKeyframeFallback, KeepsTheWorldFrameThroughASuddenTurn) {
  const FallbackRun off = RunJumpSequence(false);
  // The jump breaks the frame-to-frame track: without the fallback the odometry re-initializes there.
  EXPECT_EQ(off.results[kFallbackJumpFrame].state, TrackingState::kReinitialized);
  EXPECT_EQ(off.recovered, 0u);
  const FallbackRun on = RunJumpSequence(true);
  EXPECT_EQ(on.results[kFallbackJumpFrame].state, TrackingState::kRecovered);
  EXPECT_TRUE(on.results[kFallbackJumpFrame].is_keyframe);
  EXPECT_EQ(on.reinitialized, 0u);
  EXPECT_EQ(on.lost, 0u);
  for (size_t i = kFallbackJumpFrame + 1; i < kFallbackFrames; ++i)
    EXPECT_EQ(on.results[i].state, TrackingState::kTracking) << "frame " << i;
  // One world frame for the whole run: the SE(3)-aligned trajectory is within 1 cm of the truth.
  EXPECT_LT(on.ate_m, 0.01);
  // Frames before the jump are not touched by the fallback: the same poses with it on and off.
  for (size_t i = 0; i < kFallbackJumpFrame; ++i) {
    EXPECT_EQ(on.results[i].state, off.results[i].state);
    EXPECT_TRUE(on.results[i].world_from_cam.translation == off.results[i].world_from_cam.translation);
  }
}

}  // namespace
}  // namespace semslam::vio
