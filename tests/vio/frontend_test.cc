// Front-end: detection spread and count, KLT accuracy on a known image motion, masks, texture-
// less input; feature depth sampling; pose estimation with outliers.
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "semslam/core/so3.h"
#include "semslam/vio/feature_depth.h"
#include "semslam/vio/feature_tracker.h"
#include "semslam/vio/pose_estimator.h"
#include "test_scene.h"

namespace semslam::vio {
namespace {

Camera TestCamera() { return Camera::Pinhole(320, 240, 260.0, 260.0, 159.5, 119.5); }

GrayImage RenderGray(const testing::TestScene& scene, const Camera& cam, const Rigid3d& pose, DepthImage* depth) {
  ColorImage rgb;
  DepthImage d;
  scene.Render(cam, pose, &rgb, &d);
  if (depth != nullptr) *depth = d;
  return ToGray(rgb);
}

class DetectorTest : public ::testing::TestWithParam<DetectorType> {};

TEST_P(DetectorTest, SpreadsFeaturesWithMinimumDistance) {
  const testing::TestScene scene;
  const Camera cam = TestCamera();
  const GrayImage gray = RenderGray(scene, cam, testing::TestTrajectoryPose(0), nullptr);
  FeatureTrackerOptions o;
  o.detector = GetParam();
  o.max_features = 120;
  o.min_distance_px = 15;
  FeatureTracker tracker(o, cam);
  const auto& f = tracker.Track(gray);
  EXPECT_GT(static_cast<int>(f.size()), 60);
  EXPECT_LE(static_cast<int>(f.size()), 120);
  for (size_t i = 0; i < f.size(); ++i)
    for (size_t j = i + 1; j < f.size(); ++j) EXPECT_GE((f[i].uv - f[j].uv).norm(), 14.0);
  std::set<uint64_t> ids;
  for (const Feature& x : f) ids.insert(x.id);
  EXPECT_EQ(ids.size(), f.size());
}

INSTANTIATE_TEST_SUITE_P(All, DetectorTest,
                         ::testing::Values(DetectorType::kFast, DetectorType::kShiTomasi, DetectorType::kOrb));

TEST(FeatureTracker, KltFollowsKnownMotion) {
  // A pure rotation about the optical centre maps pixels by the homography K R^T K^-1, so the
  // expected position of each feature is known exactly without depth.
  const testing::TestScene scene;
  const Camera cam = TestCamera();
  const Rigid3d a = testing::TestTrajectoryPose(0);
  const Eigen::Quaterniond dq(Eigen::AngleAxisd(0.02, Eigen::Vector3d(0.3, 1.0, 0.1).normalized()));
  const Rigid3d b(a.rotation * dq, a.translation);
  FeatureTrackerOptions o;
  FeatureTracker tracker(o, cam);
  const auto first = tracker.Track(RenderGray(scene, cam, a, nullptr));
  const auto second = tracker.Track(RenderGray(scene, cam, b, nullptr));
  ASSERT_GT(second.size(), 50u);
  int checked = 0;
  std::vector<double> errors;
  for (const Feature& f : second) {
    if (f.track_length != 2) continue;
    const auto it = std::find_if(first.begin(), first.end(), [&](const Feature& g) { return g.id == f.id; });
    ASSERT_NE(it, first.end());
    const Eigen::Vector3d ray_b = dq.conjugate() * Eigen::Vector3d(it->xy.x(), it->xy.y(), 1.0);
    const Eigen::Vector2d expected(cam.fx * ray_b.x() / ray_b.z() + cam.cx, cam.fy * ray_b.y() / ray_b.z() + cam.cy);
    errors.push_back((f.uv - expected).norm());
    ++checked;
  }
  ASSERT_GT(checked, 40);
  std::sort(errors.begin(), errors.end());
  std::printf("KLT error px: median %.3f, 90%% %.3f, max %.3f over %d features\n", errors[errors.size() / 2],
              errors[errors.size() * 9 / 10], errors.back(), checked);
  // Bound from the estimator's noise model: KLT errors must stay well inside the 1 px feature sigma
  // and the 3 px PnP inlier threshold (measured: median 0.14 px on this 3x3-supersampled scene).
  EXPECT_LT(errors[errors.size() / 2], 0.25);
  EXPECT_LT(errors[errors.size() * 9 / 10], 0.5);
}

// Pure rotations about the optical centre (pixels move by K R^T K^-1, known without depth) with
// sudden changes of image velocity: start, constant velocity, stop, reverse. The flow prediction
// is wrong by ~26 px on the changes, beyond the capture range of the predicted first KLT pass, so
// those features must come back through the full-pyramid pass and still land on the oracle.
TEST(FeatureTracker, PredictedFlowSurvivesSuddenMotionChanges) {
  const testing::TestScene scene;
  const Camera cam = TestCamera();
  const Rigid3d a = testing::TestTrajectoryPose(0);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1.0, 0.1).normalized();
  const std::vector<double> angles = {0.0, 0.1, 0.2, 0.2, 0.1, 0.1};
  struct Config {
    bool predict;
    int predicted_levels;
  };
  for (const Config c : {Config{true, -1}, Config{true, 1}, Config{false, -1}}) {
    const bool predict = c.predict, two_stage = c.predicted_levels >= 0;
    FeatureTrackerOptions o;
    o.klt_predict_flow = c.predict;
    o.klt_predicted_levels = c.predicted_levels;
    o.rotation_prior = false;  // the constant-velocity prediction alone (the prior: next test)
    FeatureTracker tracker(o, cam);
    std::vector<Feature> prev;
    for (size_t k = 0; k < angles.size(); ++k) {
      const Eigen::Quaterniond dq(Eigen::AngleAxisd(angles[k], axis));
      const std::vector<Feature> cur =
          tracker.Track(RenderGray(scene, cam, Rigid3d(a.rotation * dq, a.translation), nullptr));
      if (k == 0) {
        prev = cur;
        continue;
      }
      // Rotation from the previous frame's camera to this one.
      const Eigen::Quaterniond step(Eigen::AngleAxisd(angles[k] - angles[k - 1], axis));
      std::vector<double> errors;
      int in_view = 0;
      for (const Feature& p : prev) {
        const Eigen::Vector3d ray = step.conjugate() * Eigen::Vector3d(p.xy.x(), p.xy.y(), 1.0);
        const Eigen::Vector2d expected(cam.fx * ray.x() / ray.z() + cam.cx, cam.fy * ray.y() / ray.z() + cam.cy);
        if (ray.z() <= 0 || expected.x() < 15 || expected.y() < 15 || expected.x() > cam.width - 16 ||
            expected.y() > cam.height - 16)
          continue;
        ++in_view;
        const auto it = std::find_if(cur.begin(), cur.end(), [&](const Feature& g) { return g.id == p.id; });
        if (it != cur.end()) errors.push_back((it->uv - expected).norm());
      }
      ASSERT_GT(in_view, 30) << "frame " << k;
      ASSERT_FALSE(errors.empty());
      std::sort(errors.begin(), errors.end());
      std::printf(
          "predict %d, predicted levels %d, frame %zu: %zu of %d features in view kept, median error %.3f px, "
          "90%% %.3f px, %d re-tracked\n",
          predict, c.predicted_levels, k, errors.size(), in_view, errors[errors.size() / 2],
          errors[errors.size() * 9 / 10], tracker.last_stats().klt_retracked);
      if (predict) {
        EXPECT_GE(static_cast<double>(errors.size()), 0.8 * in_view) << "frame " << k;
      }
      EXPECT_LT(errors[errors.size() / 2], 0.25) << "frame " << k;
      EXPECT_LT(errors[errors.size() * 9 / 10], 0.5) << "frame " << k;
      // A velocity change (stop, reverse) sends tracked features through the full-pyramid pass.
      if (two_stage && k >= 3) {
        EXPECT_GT(tracker.last_stats().klt_retracked, 0) << "frame " << k;
      }
      if (!two_stage) {
        EXPECT_EQ(tracker.last_stats().klt_retracked, 0);
      }
      prev = cur;
    }
  }
}

// The same sudden rotation changes with the rotation prior (small blurry image alignment): the
// measured inter-frame rotation equals the true one, and the KLT start positions it corrects
// are right, so features no longer need the full-pyramid re-track on the changes.
TEST(FeatureTracker, RotationPriorMeasuresSuddenRotationChanges) {
  const testing::TestScene scene;
  const Camera cam = TestCamera();
  const Rigid3d a = testing::TestTrajectoryPose(0);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1.0, 0.1).normalized();
  // Steps of 0, 0.1, 0.1, 0, -0.1, 0.05 rad: 3 rad/s at 30 Hz, started, stopped and reversed.
  const std::vector<double> angles = {0.0, 0.1, 0.2, 0.2, 0.1, 0.15};
  FeatureTrackerOptions o;
  o.rotation_prior = true;  // off by default
  FeatureTracker tracker(o, cam);
  FeatureTrackerOptions plain_options;
  plain_options.rotation_prior = false;
  FeatureTracker plain(plain_options, cam);  // the constant-velocity prediction alone, same frames
  std::vector<Feature> prev;
  for (size_t k = 0; k < angles.size(); ++k) {
    const Eigen::Quaterniond dq(Eigen::AngleAxisd(angles[k], axis));
    const GrayImage gray = RenderGray(scene, cam, Rigid3d(a.rotation * dq, a.translation), nullptr);
    const std::vector<Feature> cur = tracker.Track(gray);
    plain.Track(gray);
    if (k == 0) {
      EXPECT_FALSE(tracker.last_rotation().has_value());
      prev = cur;
      continue;
    }
    // cur_from_prev = step^-1 (world_from_cur = world_from_prev * step).
    const Eigen::Quaterniond step(Eigen::AngleAxisd(angles[k] - angles[k - 1], axis));
    const auto measured = tracker.last_rotation();
    ASSERT_TRUE(measured.has_value()) << "frame " << k;
    const double error_deg =
        Eigen::AngleAxisd(Eigen::Quaterniond(*measured) * step).angle() * 180.0 / M_PI;
    int in_view = 0, kept = 0;
    std::vector<double> errors;
    for (const Feature& p : prev) {
      const Eigen::Vector3d ray = step.conjugate() * Eigen::Vector3d(p.xy.x(), p.xy.y(), 1.0);
      const Eigen::Vector2d expected(cam.fx * ray.x() / ray.z() + cam.cx, cam.fy * ray.y() / ray.z() + cam.cy);
      if (ray.z() <= 0 || expected.x() < 15 || expected.y() < 15 || expected.x() > cam.width - 16 ||
          expected.y() > cam.height - 16)
        continue;
      ++in_view;
      const auto it = std::find_if(cur.begin(), cur.end(), [&](const Feature& g) { return g.id == p.id; });
      if (it == cur.end()) continue;
      ++kept;
      errors.push_back((it->uv - expected).norm());
    }
    ASSERT_GT(in_view, 30);
    std::sort(errors.begin(), errors.end());
    std::printf("rotation prior frame %zu: error %.3f deg, %d of %d kept, median %.3f px, %d re-tracked (%d without)\n",
                k, error_deg, kept, in_view, errors[errors.size() / 2], tracker.last_stats().klt_retracked,
                plain.last_stats().klt_retracked);
    // At 80 columns one small-image pixel is 0.9 deg here; the alignment is sub-pixel.
    EXPECT_LT(error_deg, 0.3) << "frame " << k;
    EXPECT_GE(kept, 0.9 * in_view) << "frame " << k;
    EXPECT_LT(errors[errors.size() / 2], 0.25) << "frame " << k;
    EXPECT_LT(errors[errors.size() * 9 / 10], 0.5) << "frame " << k;
    // On the velocity changes (frames 3-5) the corrected guesses are within the predicted pass'
    // reach: less than half the re-tracks of the constant-velocity prediction (features leaving
    // the view fail both ways).
    if (k >= 3) {
      EXPECT_LT(2 * tracker.last_stats().klt_retracked, plain.last_stats().klt_retracked) << "frame " << k;
    }
    prev = cur;
  }
}

TEST(FeatureTracker, MaskExcludesPixelsAndBlankImageGivesNoFeatures) {
  const testing::TestScene scene;
  const Camera cam = TestCamera();
  const GrayImage gray = RenderGray(scene, cam, testing::TestTrajectoryPose(0), nullptr);
  GrayImage mask(cam.width, cam.height, 1, 255);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width / 2; ++x) mask.at(x, y) = 0;
  FeatureTracker tracker(FeatureTrackerOptions(), cam);
  const auto& f = tracker.Track(gray, &mask);
  ASSERT_FALSE(f.empty());
  for (const Feature& x : f) EXPECT_GE(x.uv.x(), cam.width / 2 - 0.5);
  // Masking the other half on the next frame drops everything that was tracked.
  GrayImage mask2(cam.width, cam.height, 1, 255);
  for (int y = 0; y < cam.height; ++y)
    for (int x = cam.width / 2 - 25; x < cam.width; ++x) mask2.at(x, y) = 0;
  const auto& g = tracker.Track(gray, &mask2);
  for (const Feature& x : g) EXPECT_LT(x.uv.x(), cam.width / 2 - 25);
  EXPECT_GT(tracker.last_stats().masked, 0);

  FeatureTracker blank_tracker(FeatureTrackerOptions(), cam);
  const GrayImage blank(cam.width, cam.height, 1, 128);
  EXPECT_TRUE(blank_tracker.Track(blank).empty());
  EXPECT_TRUE(blank_tracker.Track(GrayImage()).empty());
}

// Detection hysteresis: with detect_below_fraction 0.9 a frame that lost 5 % of the features
// detects nothing, one that lost 20 % refills; with 1.0 every loss is refilled (VINS scheme).
// The same image is tracked again (zero motion), so only the removed features are missing.
TEST(FeatureTracker, DetectsOnlyWhenTheCountDropsBelowTheFraction) {
  const testing::TestScene scene;
  const Camera cam = TestCamera();
  const GrayImage gray = RenderGray(scene, cam, testing::TestTrajectoryPose(0), nullptr);
  for (const double fraction : {0.9, 1.0}) {
    FeatureTrackerOptions o;
    o.max_features = 60;
    o.detect_below_fraction = fraction;
    FeatureTracker tracker(o, cam);
    const std::vector<Feature> first = tracker.Track(gray);
    ASSERT_EQ(first.size(), 60u);
    tracker.Remove({first[0].id, first[1].id, first[2].id});
    tracker.Track(gray);
    if (fraction < 1) {
      EXPECT_EQ(tracker.last_stats().detected, 0);
      EXPECT_EQ(tracker.features().size(), 57u);
      std::vector<uint64_t> drop;
      for (size_t i = 3; i < 13; ++i) drop.push_back(first[i].id);
      tracker.Remove(drop);
      tracker.Track(gray);
      EXPECT_GT(tracker.last_stats().detected, 0);
      EXPECT_GT(tracker.features().size(), 47u);
    } else {
      EXPECT_GT(tracker.last_stats().detected, 0);
      EXPECT_GT(tracker.features().size(), 57u);
    }
  }
  FeatureTrackerOptions bad;
  bad.detect_below_fraction = 0;
  EXPECT_FALSE(bad.Check().ok());
  bad = FeatureTrackerOptions();
  bad.fast_max_threshold = bad.fast_threshold - 1;
  EXPECT_FALSE(bad.Check().ok());
}

TEST(FeatureDepth, MedianValidityAndEdges) {
  DepthImage d(20, 20, 1, 2.0f);
  FeatureDepthOptions o;
  auto z = SampleFeatureDepth(d, Eigen::Vector2d(10, 10), o);
  ASSERT_TRUE(z.has_value());
  EXPECT_DOUBLE_EQ(*z, 2.0);
  d.at(11, 10) = 0.0f;  // one invalid pixel: still a median of the valid ones
  d.at(9, 9) = 2.01f;
  z = SampleFeatureDepth(d, Eigen::Vector2d(10, 10), o);
  ASSERT_TRUE(z.has_value());
  EXPECT_DOUBLE_EQ(*z, 2.0);
  for (int y = 0; y < 20; ++y)
    for (int x = 10; x < 20; ++x) d.at(x, y) = 3.0f;  // depth edge through the window
  EXPECT_FALSE(SampleFeatureDepth(d, Eigen::Vector2d(10, 10), o).has_value());
  EXPECT_TRUE(SampleFeatureDepth(d, Eigen::Vector2d(15, 10), o).has_value());
  DepthImage empty_window(20, 20, 1, 0.0f);
  EXPECT_FALSE(SampleFeatureDepth(empty_window, Eigen::Vector2d(5, 5), o).has_value());
  DepthImage far(20, 20, 1, 9.0f);
  EXPECT_FALSE(SampleFeatureDepth(far, Eigen::Vector2d(5, 5), o).has_value());
  EXPECT_FALSE(SampleFeatureDepth(DepthImage(), Eigen::Vector2d(5, 5), o).has_value());
}

TEST(DepthNoise, GrowsQuadratically) {
  DepthNoiseModel m;
  EXPECT_DOUBLE_EQ(m.Sigma(0.3), m.sigma0_m);
  EXPECT_NEAR(m.Sigma(2.4), 0.0012 + 0.0019 * 4.0, 1e-12);
}

std::vector<Correspondence> MakeCorrespondences(const Rigid3d& world_from_cam, int n, double outlier_fraction,
                                                bool depth, std::vector<char>* is_outlier) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> px(0, 0.5 / 500.0);
  std::vector<Correspondence> c;
  is_outlier->clear();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d pc(1.5 * u(rng), 1.0 * u(rng), 3.0 + u(rng));
    Correspondence k;
    k.p_world = world_from_cam * pc;
    k.xy = Eigen::Vector2d(pc.x() / pc.z() + px(rng), pc.y() / pc.z() + px(rng));
    k.depth_m = depth ? pc.z() : 0.0;
    const bool out = i < outlier_fraction * n;
    if (out) k.p_world += Eigen::Vector3d(0.5 * u(rng) + 0.4, 0.5 * u(rng) - 0.4, 0.3 * u(rng));
    c.push_back(k);
    is_outlier->push_back(out ? 1 : 0);
  }
  return c;
}

TEST(PoseEstimator, RecoversPoseWithOutliersWithAndWithoutDepth) {
  const Rigid3d truth(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1, 0.1).normalized())),
                      Eigen::Vector3d(0.3, -0.2, 0.5));
  for (bool depth : {true, false}) {
    std::vector<char> is_outlier;
    const auto c = MakeCorrespondences(truth, 150, 0.3, depth, &is_outlier);
    PoseEstimatorOptions o;
    const PoseEstimate e = EstimatePose(c, Rigid3d::Identity(), 500.0, 42, o);
    ASSERT_TRUE(e.ok) << "depth=" << depth;
    EXPECT_LT(TranslationDistance(e.world_from_cam, truth), 0.01) << "depth=" << depth;
    EXPECT_LT(RotationDistanceRad(e.world_from_cam, truth), 0.003) << "depth=" << depth;
    int wrong = 0;
    for (size_t i = 0; i < c.size(); ++i) wrong += (e.inliers[i] != 0) == (is_outlier[i] != 0) ? 1 : 0;
    EXPECT_LT(wrong, 5) << "depth=" << depth;
    // Deterministic for a fixed seed.
    const PoseEstimate again = EstimatePose(c, Rigid3d::Identity(), 500.0, 42, o);
    EXPECT_EQ(again.world_from_cam.translation, e.world_from_cam.translation);
  }
}

TEST(PoseEstimator, FailsCleanlyOnTooFewPoints) {
  std::vector<char> is_outlier;
  const auto c = MakeCorrespondences(Rigid3d::Identity(), 3, 0.0, true, &is_outlier);
  EXPECT_FALSE(EstimatePose(c, Rigid3d::Identity(), 500.0, 1, PoseEstimatorOptions()).ok);
  EXPECT_FALSE(EstimatePose({}, Rigid3d::Identity(), 500.0, 1, PoseEstimatorOptions()).ok);
}

TEST(PoseEstimator, AlignPointsIsExactOnNoiseFreeData) {
  const Rigid3d b_from_a(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d(1, 2, 3).normalized())),
                         Eigen::Vector3d(1, 2, 3));
  std::vector<Eigen::Vector3d> a{{0, 0, 1}, {1, 0, 2}, {0, 1, 3}, {1, 1, 1}}, b;
  for (const auto& p : a) b.push_back(b_from_a * p);
  Rigid3d est;
  ASSERT_TRUE(AlignPoints(a, b, &est));
  EXPECT_LT(TranslationDistance(est, b_from_a), 1e-9);
  EXPECT_LT(RotationDistanceRad(est, b_from_a), 1e-9);
  EXPECT_FALSE(AlignPoints({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}, {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}, &est));
}

}  // namespace
}  // namespace semslam::vio
