// The fast-rotation segment of the indoor camera paths (SynthOptions::fast_rotation_*, issue 16's
// "fast rotation with motion blur"): the yaw gains the documented offset at every waypoint, the
// spline turns at the requested rate inside the segment, and nothing else changes.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "semslam/synth/synth.h"
#include "semslam/synth/trajectory_gen.h"

namespace semslam::synth {
namespace {

SynthOptions FastRotationTestOptions(const std::string& style, double duration_s) {
  SynthOptions o;
  o.out_dir = "unused";
  o.frames = 240;  // 8 s
  o.width = 64;
  o.height = 48;
  o.seed = 5;
  o.trajectory = style;
  o.fast_rotation_start_s = 2.0;
  o.fast_rotation_duration_s = duration_s;
  o.fast_rotation_rate_rad_s = 2.5;
  return o;
}

// Yaw rate about the world vertical of the body (d yaw / dt for the ZYX angles at any pitch/roll).
double FastRotationWorldYawRate(const PoseState& s) { return (s.world_from_body.rotation * s.omega_body).z(); }

TEST(SynthFastRotation, TurnsAtTheRateInsideTheSegmentAndKeepsTheRestOfThePath) {
  for (const std::string style : {"handheld", "wheeled_normal", "uav"}) {
    auto base = PrepareSynth(FastRotationTestOptions(style, 0.0));
    auto fast = PrepareSynth(FastRotationTestOptions(style, 3.0));
    ASSERT_TRUE(base.ok() && fast.ok()) << style;
    const int64_t first = fast->frame_stamps_ns.front();
    const int64_t start = first + 2000000000, end = start + 3000000000;
    TrajectoryOptions t;
    t.fast_rotation_start_ns = start;
    t.fast_rotation_end_ns = end;
    t.fast_rotation_rate_rad_s = 2.5;
    // Full turn of the segment: rate x (duration - ramp) = 2.5 x 2.5 rad.
    EXPECT_NEAR(FastRotationYawOffset(t, end + 1), 6.25, 1e-12);
    EXPECT_EQ(FastRotationYawOffset(t, start - 1), 0.0);
    // Position, pitch and roll are the base path's everywhere (same waypoints, separate channels).
    double max_rate_diff = 0, min_mid_rate = 1e9;
    for (int64_t ts = first; ts <= fast->frame_stamps_ns.back(); ts += 100000000) {
      const PoseState b = base->spline.Evaluate(ts), f = fast->spline.Evaluate(ts);
      EXPECT_NEAR((b.world_from_body.translation - f.world_from_body.translation).norm(), 0.0, 1e-9) << style;
      EXPECT_NEAR(f.ypr.y(), b.ypr.y(), 1e-9) << style;
      EXPECT_NEAR(f.ypr.z(), b.ypr.z(), 1e-9) << style;
      const double extra = FastRotationWorldYawRate(f) - FastRotationWorldYawRate(b);
      if (ts >= start + 1000000000 && ts <= end - 1000000000) min_mid_rate = std::min(min_mid_rate, extra);
      max_rate_diff = std::max(max_rate_diff, std::abs(extra));
    }
    // The yaw offset is exact where a waypoint lies: every 2 s is one for the 0.4 and 0.5 s grids.
    for (int64_t ts = 2000000000; ts <= fast->frame_stamps_ns.back(); ts += 2000000000) {
      if (ts < first) continue;
      EXPECT_NEAR(fast->spline.Evaluate(ts).ypr.x() - base->spline.Evaluate(ts).ypr.x(), FastRotationYawOffset(t, ts),
                  1e-9)
          << style << " t " << ts;
    }
    // From 1 s after the start to 1 s before the end the extra rate is the requested one within
    // 10 % (measured 2.43-2.71 rad/s), and it never exceeds it by more than 10 %. Nearer the ramps
    // the 0.4-0.6 s knots smooth the profile (82 % of the rate at the end of the first ramp).
    std::printf("%s: extra yaw rate, min over the middle second %.3f, max %.3f rad/s\n", style.c_str(), min_mid_rate, max_rate_diff);
    EXPECT_GT(min_mid_rate, 0.9 * 2.5) << style;
    EXPECT_LT(max_rate_diff, 1.1 * 2.5) << style;
    // Away from the segment (1.5 s before it) the path is the base path within 1 mrad.
    const int64_t before = start - 1500000000;
    EXPECT_NEAR(fast->spline.Evaluate(before).ypr.x(), base->spline.Evaluate(before).ypr.x(), 1e-3) << style;
  }
}

TEST(SynthFastRotation, RejectsTheTerrainSceneAndAbsurdRates) {
  SynthOptions o = FastRotationTestOptions("survey_nadir", 1.0);
  o.scene = SceneKind::kTerrain;
  EXPECT_FALSE(o.Check().ok());
  o = FastRotationTestOptions("handheld", 1.0);
  EXPECT_TRUE(o.Check().ok());
  o.fast_rotation_rate_rad_s = 50;
  EXPECT_FALSE(o.Check().ok());
  o.fast_rotation_rate_rad_s = 2.5;
  o.fast_rotation_duration_s = -1;
  EXPECT_FALSE(o.Check().ok());
}

}  // namespace
}  // namespace semslam::synth
