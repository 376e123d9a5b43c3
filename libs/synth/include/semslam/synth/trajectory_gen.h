// Camera/IMU paths in the styles of the papers' data, as pose splines through seeded
// waypoints. The spline is the IMU (body) trajectory world_from_imu; the camera is
// world_from_cam = world_from_imu * imu_from_cam (CameraMount()).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"
#include "semslam/synth/scene.h"
#include "semslam/synth/spline.h"

namespace semslam::synth {

enum class TrajectoryStyle {
  kHandheld,       // walking loop inside the room, looking outwards with yaw/pitch sway, ~0.45 m/s
  kWheeledSlow,    // planar (z, pitch, roll constant), heading along the path, 0.25 m/s
  kWheeledNormal,  // 0.5 m/s
  kWheeledFast,    // 1.0 m/s
  kUav,            // 6-DoF indoor flight, altitude changes, tilt with acceleration, ~1.2 m/s
  kSurveyNadir,    // aerial lawnmower survey, camera looking straight down (terrain)
  kSurveyOblique,  // aerial survey with the camera tilted forward from nadir (terrain)
};

const char* TrajectoryStyleName(TrajectoryStyle style);  // "handheld", "wheeled_slow", ..., "survey_oblique"
Expected<TrajectoryStyle> ParseTrajectoryStyle(const std::string& name);
std::vector<std::string> TrajectoryStyleNames();

struct TrajectoryOptions {
  TrajectoryStyle style = TrajectoryStyle::kHandheld;
  int64_t start_ns = 1000000000;  // the spline covers [start_ns, end_ns] (plus margins)
  int64_t end_ns = 11000000000;
  uint64_t seed = 1;
  double speed_scale = 1.0;        // multiplies the style's nominal speed
  double altitude_m = 60.0;        // surveys: height above z = 0
  double oblique_deg = 35.0;       // survey_oblique: camera tilt from nadir
  double line_spacing_m = 0.0;     // surveys: distance between lines (0: from the footprint, 70% side overlap)
  double survey_speed_m_s = 6.0;   // surveys: ground speed
  double hfov_deg = 62.0;          // surveys: camera horizontal field of view for the footprint
  // Indoor styles: a fast turn about the vertical (TUM fr1/fr2 "360"-like) over
  // [fast_rotation_start_ns, fast_rotation_end_ns): the yaw gains fast_rotation_rate_rad_s on top of
  // the style's own yaw, ramped in and out by raised cosines (fast_rotation_ramp_s each, at most a
  // quarter of the segment), so the camera ends turned by rate * (duration - ramp) and keeps that
  // offset. end <= start = none. The segment shapes the waypoints (knots 0.4-0.6 s apart), so the
  // spline's yaw rate follows the profile smoothly (docs/synth.md "A fast rotation").
  int64_t fast_rotation_start_ns = 0, fast_rotation_end_ns = 0;
  double fast_rotation_rate_rad_s = 2.5;
  double fast_rotation_ramp_s = 0.5;
  Status Check() const;
};

// Pose spline (world_from_imu) for the style in `scene` (uses scene.free_space). Knots are
// multiples of 100 ms from t = 0, so IMU grids at 200/400/1000 Hz from 1 s never straddle one.
Expected<PoseSpline> MakeTrajectory(const Scene& scene, const TrajectoryOptions& options);

// Camera mount imu_from_cam for the style: forward-looking (handheld, wheeled, UAV) or
// downward (surveys), with a small lever arm.
Rigid3d CameraMount(TrajectoryStyle style, double oblique_deg = 35.0);

// The yaw added by the fast-rotation segment of `options` at t_ns (0 before it, its full turn after).
double FastRotationYawOffset(const TrajectoryOptions& options, int64_t t_ns);

}  // namespace semslam::synth
