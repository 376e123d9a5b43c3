// Back-end and whole odometry on ray-cast sequences with exact ground truth.
#include <random>

#include <gtest/gtest.h>

#include "semslam/core/so3.h"
#include "semslam/eval/alignment.h"
#include "semslam/eval/trajectory_metrics.h"
#include "semslam/vio/odometry.h"
#include "semslam/vio/sliding_window.h"
#include "test_scene.h"

namespace semslam::vio {
namespace {

Camera TestCamera() { return Camera::Pinhole(320, 240, 260.0, 260.0, 159.5, 119.5); }

double AteRmse(const std::vector<Rigid3d>& gt, const std::vector<Rigid3d>& est) {
  std::vector<int64_t> t(gt.size());
  for (size_t i = 0; i < t.size(); ++i) t[i] = static_cast<int64_t>(i) * 33333333;
  eval::AlignmentOptions ao;
  ao.method = eval::AlignmentMethod::kSe3;
  auto al = eval::AlignTrajectories(gt, est, t, ao);
  EXPECT_TRUE(al.ok()) << al.status().ToString();
  if (!al.ok()) return 1e9;
  return eval::ComputeAte(gt, eval::ApplyAlignment(al->gt_from_est, est)).translation_m.rmse;
}

struct Sequence {
  std::vector<GrayImage> gray;
  std::vector<DepthImage> depth;
  std::vector<Rigid3d> gt;
};

// The 200-frame rendering is shared by the tests (rendering dominates their run time).
const Sequence& BaseSequence() {
  static const Sequence s = [] {
    const testing::TestScene scene;
    const Camera cam = TestCamera();
    Sequence out;
    for (size_t i = 0; i < 200; ++i) {
      ColorImage rgb;
      DepthImage depth;
      const Rigid3d pose = testing::TestTrajectoryPose(i);
      scene.Render(cam, pose, &rgb, &depth);
      out.gray.push_back(ToGray(rgb));
      out.depth.push_back(depth);
      out.gt.push_back(pose);
    }
    return out;
  }();
  return s;
}

// The base sequence with depth noise drawn from the depth noise model (scale x sigma(z)).
Sequence NoisySequence(double depth_noise_scale, uint32_t seed) {
  Sequence s = BaseSequence();
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  DepthNoiseModel noise;
  for (DepthImage& depth : s.depth) {
    for (size_t p = 0; p < depth.num_pixels(); ++p) {
      float& z = depth.data()[p];
      if (z > 0) z = static_cast<float>(z + depth_noise_scale * noise.Sigma(z) * g(rng));
    }
  }
  return s;
}

std::vector<FrameResult> RunOdometry(const Sequence& s, const OdometryOptions& o, std::vector<Rigid3d>* poses) {
  RgbdOdometry odo(o, TestCamera());
  std::vector<FrameResult> r;
  for (size_t i = 0; i < s.gray.size(); ++i)
    r.push_back(odo.Process(i, static_cast<int64_t>(i) * 33333333, s.gray[i], s.depth[i]));
  *poses = odo.FinalPoses();
  return r;
}

// The camera turning in place about its vertical axis from the trajectory's first pose.
Sequence TurnInPlace(size_t frames, double rad_per_frame) {
  const testing::TestScene scene;
  const Camera cam = TestCamera();
  const Rigid3d start = testing::TestTrajectoryPose(0);
  Sequence s;
  for (size_t i = 0; i < frames; ++i) {
    const Rigid3d pose(
        start.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(rad_per_frame * i, Eigen::Vector3d::UnitY())),
        start.translation);
    ColorImage rgb;
    DepthImage depth;
    scene.Render(cam, pose, &rgb, &depth);
    s.gray.push_back(ToGray(rgb));
    s.depth.push_back(depth);
    s.gt.push_back(pose);
  }
  return s;
}

// Motion relative to the first frame within 5 mm and 0.002 rad of the truth (the first pose is the identity).
void ExpectRelativePosesMatch(const Sequence& s, const std::vector<Rigid3d>& poses) {
  for (size_t i = 1; i < poses.size(); ++i) {
    const Rigid3d gt_rel = s.gt[0].Inverse() * s.gt[i], est_rel = poses[0].Inverse() * poses[i];
    EXPECT_LT((gt_rel.translation - est_rel.translation).norm(), 0.005) << "frame " << i;
    EXPECT_LT(gt_rel.rotation.angularDistance(est_rel.rotation), 0.002) << "frame " << i;
  }
}

TEST(SlidingWindow, ConvergesAndMarginalizesOnExactData) {
  // Landmarks on a wall, keyframes moving sideways; initial poses perturbed.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 200; ++i) points.emplace_back(2.0 * u(rng), 1.5 * u(rng), 4.0 + 0.5 * u(rng));
  SlidingWindowOptions o;
  o.window_size = 5;
  SlidingWindow window(o, 300.0);
  std::vector<Rigid3d> truth;
  for (int k = 0; k < 12; ++k) {
    const Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.02 * k, Eigen::Vector3d::UnitY())),
                       Eigen::Vector3d(0.05 * k, 0.01 * k, 0.0));
    truth.push_back(pose);
    std::vector<std::pair<uint64_t, Observation>> obs;
    std::vector<std::pair<uint64_t, Observation>> fresh;
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d pc = pose.Inverse() * points[i];
      Observation ob;
      ob.xy = Eigen::Vector2d(pc.x() / pc.z(), pc.y() / pc.z());
      ob.depth_m = (i % 2 == 0) ? pc.z() : 0.0;  // half the observations with depth
      if (window.FindLandmark(i) != nullptr)
        obs.emplace_back(i, ob);
      else
        fresh.emplace_back(i, ob);
    }
    Vector6d noise;
    noise << 0.01, -0.01, 0.005, 0.002, -0.003, 0.001;
    const Rigid3d start =
        k == 0 ? pose : Rigid3d(pose.rotation * ExpSO3(noise.tail<3>()), pose.translation + noise.head<3>());
    window.AddKeyframe(k, start, obs);
    for (const auto& [id, ob] : fresh) {
      // Landmarks start 2 cm off their true position.
      window.AddLandmark(id, points[id] + Eigen::Vector3d(0.02, -0.01, 0.02), ob);
    }
    window.Optimize();
  }
  EXPECT_TRUE(window.has_prior());
  EXPECT_EQ(window.keyframe_poses().size(), 5u);
  EXPECT_EQ(window.retired_keyframes().size(), 7u);
  for (const auto& [id, pose] : window.keyframe_poses()) {
    EXPECT_LT(TranslationDistance(pose, truth[id]), 1e-5) << "keyframe " << id;
    EXPECT_LT(RotationDistanceRad(pose, truth[id]), 1e-6) << "keyframe " << id;
  }
}

TEST(RgbdOdometry, NoiseFreeSequenceBelowOneCentimetre) {
  const Sequence& s = BaseSequence();
  std::vector<Rigid3d> poses;
  const auto r = RunOdometry(s, OdometryOptions(), &poses);
  ASSERT_EQ(poses.size(), s.gt.size());
  for (const FrameResult& f : r) EXPECT_EQ(f.state, TrackingState::kTracking) << "frame " << f.index;
  const double ate = AteRmse(s.gt, poses);
  EXPECT_LT(ate, 0.01);
  std::printf("noise-free ATE RMSE %.4f m over %zu frames (ray-cast room)\n", ate, poses.size());
}

TEST(RgbdOdometry, NoisyDepthBelowTwoCentimetresAndDeterministic) {
  const Sequence s = NoisySequence(1.0, 5);
  std::vector<Rigid3d> a, b;
  RunOdometry(s, OdometryOptions(), &a);
  const double ate = AteRmse(s.gt, a);
  EXPECT_LT(ate, 0.02);
  std::printf("noisy-depth ATE RMSE %.4f m over %zu frames\n", ate, a.size());
  // Same seed, same input: bit-identical trajectory.
  Sequence shorter = s;
  shorter.gray.resize(80);
  shorter.depth.resize(80);
  RunOdometry(shorter, OdometryOptions(), &a);
  RunOdometry(shorter, OdometryOptions(), &b);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].translation, b[i].translation) << i;
    EXPECT_EQ(a[i].rotation.coeffs(), b[i].rotation.coeffs()) << i;
  }
}

// A camera turning in place moves every pixel (raw parallax ~4.6 px per frame at the 460 px
// virtual focal) but has no translation parallax at all: with compensate_rotation only the
// max-interval rule makes keyframes; without it the parallax rule fires every few frames.
TEST(RgbdOdometry, RotationCompensatedParallaxIgnoresPureRotation) {
  const Sequence s = TurnInPlace(14, 0.01);
  for (const bool compensate : {false, true}) {
    OdometryOptions o;
    o.keyframe.compensate_rotation = compensate;
    o.keyframe.max_interval_frames = 10;
    std::vector<Rigid3d> poses;
    const auto r = RunOdometry(s, o, &poses);
    std::vector<size_t> keyframes;
    for (size_t i = 0; i < r.size(); ++i) {
      EXPECT_NE(r[i].state, TrackingState::kLost) << "frame " << i;
      if (r[i].is_keyframe) keyframes.push_back(i);
    }
    if (compensate) {
      EXPECT_EQ(keyframes, (std::vector<size_t>{0, 10}));
    } else {
      EXPECT_GE(keyframes.size(), 5u);
    }
    // Poses stay right either way.
    ExpectRelativePosesMatch(s, poses);
  }
}

// A fast turn (raw parallax ~13.8 px per frame at the 460 px virtual focal, above the 10 px
// criterion every frame): with min_parallax_interval_frames 1 every frame is a keyframe; with 2
// keyframes are two frames apart; the poses stay right either way.
TEST(RgbdOdometry, MinParallaxIntervalSpacesKeyframesOfAFastCamera) {
  const Sequence s = TurnInPlace(9, 0.03);
  for (const int interval : {1, 2}) {
    OdometryOptions o;
    o.keyframe.min_parallax_interval_frames = interval;
    std::vector<Rigid3d> poses;
    const auto r = RunOdometry(s, o, &poses);
    std::vector<size_t> keyframes;
    for (size_t i = 0; i < r.size(); ++i) {
      EXPECT_NE(r[i].state, TrackingState::kLost) << "frame " << i;
      if (r[i].is_keyframe) keyframes.push_back(i);
    }
    if (interval == 1) {
      EXPECT_EQ(keyframes.size(), s.gray.size());
    } else {
      EXPECT_EQ(keyframes, (std::vector<size_t>{0, 2, 4, 6, 8}));
    }
    ExpectRelativePosesMatch(s, poses);
  }
  OdometryOptions bad;
  bad.keyframe.min_parallax_interval_frames = 0;
  EXPECT_FALSE(bad.Check().ok());
}

TEST(RgbdOdometry, SurvivesFramesWithoutDepthOrTextureAndReportsTheGap) {
  Sequence s = BaseSequence();
  s.gray.resize(150);
  s.depth.resize(150);
  s.gt.resize(150);
  for (size_t i = 40; i < 46; ++i) s.depth[i] = DepthImage();  // no depth: PnP on 2D only
  for (size_t i = 80; i < 86; ++i) {
    s.gray[i] = GrayImage(320, 240, 1, 90);  // no texture: tracking lost
    s.depth[i] = DepthImage(320, 240, 1, 0.0f);
  }
  std::vector<Rigid3d> poses;
  const auto r = RunOdometry(s, OdometryOptions(), &poses);
  ASSERT_EQ(poses.size(), 150u);
  for (size_t i = 40; i < 46; ++i) EXPECT_EQ(r[i].state, TrackingState::kTracking) << i;
  for (size_t i = 80; i < 86; ++i) EXPECT_EQ(r[i].state, TrackingState::kLost) << i;
  EXPECT_EQ(r[86].state, TrackingState::kReinitialized);
  for (size_t i = 87; i < 150; ++i) EXPECT_EQ(r[i].state, TrackingState::kTracking) << i;
  // Before the gap the trajectory is accurate.
  std::vector<Rigid3d> gt_head(s.gt.begin(), s.gt.begin() + 80), est_head(poses.begin(), poses.begin() + 80);
  EXPECT_LT(AteRmse(gt_head, est_head), 0.01);
  for (const Rigid3d& p : poses) EXPECT_TRUE(p.translation.allFinite());
}

}  // namespace
}  // namespace semslam::vio
