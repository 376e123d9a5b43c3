#include "semslam/synth/trajectory_gen.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace semslam::synth {
namespace {

struct StyleInfo {
  TrajectoryStyle style;
  const char* name;
};
constexpr StyleInfo kStyles[] = {
    {TrajectoryStyle::kHandheld, "handheld"},          {TrajectoryStyle::kWheeledSlow, "wheeled_slow"},
    {TrajectoryStyle::kWheeledNormal, "wheeled_normal"}, {TrajectoryStyle::kWheeledFast, "wheeled_fast"},
    {TrajectoryStyle::kUav, "uav"},                    {TrajectoryStyle::kSurveyNadir, "survey_nadir"},
    {TrajectoryStyle::kSurveyOblique, "survey_oblique"},
};

constexpr int64_t kMs = 1000000;

// Indoor loop around the centre of the free space.
Expected<PoseSpline> IndoorLoop(const Scene& scene, const TrajectoryOptions& o, int64_t t0, int64_t t1) {
  internal::Rng rng(internal::HashCombine(o.seed, 0x7A11ull));
  const Eigen::AlignedBox3d& fs = scene.free_space;
  if (fs.isEmpty()) return FailedPrecondition("scene has no free space for a camera path");
  const Eigen::Vector3d c = fs.center();
  const Eigen::Vector3d half = 0.5 * fs.sizes();
  double speed = 0.45, dt_s = 0.5, a_frac = 0.7;
  switch (o.style) {
    case TrajectoryStyle::kWheeledSlow: speed = 0.25; dt_s = 0.6; break;
    case TrajectoryStyle::kWheeledNormal: speed = 0.5; dt_s = 0.5; break;
    case TrajectoryStyle::kWheeledFast: speed = 1.0; dt_s = 0.4; break;
    case TrajectoryStyle::kUav: speed = 1.2; dt_s = 0.4; break;
    default: break;
  }
  speed *= o.speed_scale;
  const int64_t dt = static_cast<int64_t>(std::llround(dt_s * 10)) * 100 * kMs;
  const double ax = a_frac * half.x(), ay = a_frac * half.y();
  const double r_mean = 0.5 * (ax + ay);
  const int64_t first = (t0 / dt) - 2, last = (t1 / dt) + 3;
  std::vector<Waypoint> wps;
  double phi = rng.Uniform(0, 2 * M_PI);
  const double dir = rng.Bernoulli(0.5) ? 1.0 : -1.0;
  const double sway_phase = rng.Uniform(0, 2 * M_PI);
  for (int64_t k = first; k <= last; ++k) {
    const double t = static_cast<double>(k * dt) * 1e-9;
    const double r_jit = 1.0 + 0.12 * std::sin(0.45 * t + sway_phase);
    Waypoint w;
    w.position = Eigen::Vector3d(c.x() + ax * r_jit * std::cos(phi), c.y() + ay * r_jit * std::sin(phi), 0);
    const double tangent = phi + dir * M_PI / 2;
    switch (o.style) {
      case TrajectoryStyle::kHandheld:
        w.position.x() += 0.06 * rng.Normal();
        w.position.y() += 0.06 * rng.Normal();
        w.position.z() = 1.45 + 0.04 * std::sin(2 * M_PI * 0.9 * t) + 0.03 * rng.Normal();
        w.yaw = phi + 0.45 * std::sin(0.35 * t + sway_phase) + 0.08 * rng.Normal();
        w.pitch = 0.22 + 0.08 * std::sin(0.5 * t) + 0.03 * rng.Normal();
        w.roll = 0.04 * rng.Normal();
        break;
      case TrajectoryStyle::kUav:
        w.position.z() = 1.3 + 0.35 * std::sin(0.4 * t + sway_phase) + 0.05 * rng.Normal();
        w.yaw = tangent - dir * (0.6 + 0.4 * std::sin(0.3 * t));
        w.pitch = 0.12 * std::sin(0.9 * t) + 0.05 * rng.Normal();
        w.roll = 0.12 * std::sin(0.7 * t + 1.0) + 0.05 * rng.Normal();
        break;
      default:  // wheeled: planar, heading along the path
        w.position.z() = 0.6;
        w.yaw = tangent;
        break;
    }
    w.yaw += FastRotationYawOffset(o, k * dt);
    wps.push_back(w);
    phi += dir * speed * dt_s / r_mean;
  }
  return PoseSpline::Through(first * dt, dt, wps);
}

Expected<PoseSpline> Survey(const Scene& scene, const TrajectoryOptions& o, int64_t t0, int64_t t1) {
  const Eigen::AlignedBox3d& fs = scene.free_space;
  if (fs.isEmpty()) return FailedPrecondition("scene has no survey area");
  const int64_t dt = 1000 * kMs;
  const double dt_s = 1.0;
  const double v = o.survey_speed_m_s * o.speed_scale;
  const int64_t first = (t0 / dt) - 2, last = (t1 / dt) + 3;
  const double needed = v * static_cast<double>((last - first) * dt) * 1e-9;
  const double footprint = 2 * o.altitude_m * std::tan(0.5 * o.hfov_deg * M_PI / 180);
  double spacing = o.line_spacing_m > 0 ? o.line_spacing_m : 0.3 * footprint;
  const double x0 = fs.min().x(), x1 = fs.max().x(), y0 = fs.min().y(), y1 = fs.max().y();
  const double line = std::max(1.0, std::min(x1 - x0, needed));
  const double lap = line + M_PI * spacing / 2;
  const int lines = std::max(1, static_cast<int>(std::ceil(needed / lap)));
  if (lines > 1 && spacing * (lines - 1) > (y1 - y0)) spacing = (y1 - y0) / (lines - 1);
  const double r = spacing / 2;
  const double xs = 0.5 * (x0 + x1) - 0.5 * line;
  const double ys = 0.5 * (y0 + y1) - 0.5 * spacing * (lines - 1);
  // Arc-length parametrised lawnmower: lines along x joined by half circles.
  auto at = [&](double s, Eigen::Vector2d* p, double* heading) {
    const double turn = M_PI * r;
    const int j = std::min(lines - 1, static_cast<int>(std::floor(s / (line + turn))));
    double rem = s - j * (line + turn);
    const bool forward = (j % 2) == 0;
    const double y = ys + j * spacing;
    if (rem <= line || j == lines - 1) {
      *p = Eigen::Vector2d(forward ? xs + rem : xs + line - rem, y);
      *heading = forward ? 0.0 : M_PI;
      return;
    }
    const double a = (rem - line) / r;  // angle along the half circle
    const double cxv = forward ? xs + line : xs;
    const double sgn = forward ? 1.0 : -1.0;
    *p = Eigen::Vector2d(cxv + sgn * r * std::sin(a), y + r - r * std::cos(a));
    *heading = forward ? a : M_PI + a;
  };
  std::vector<Waypoint> wps;
  double prev_heading = 0;
  for (int64_t k = first; k <= last; ++k) {
    Eigen::Vector2d p;
    double heading;
    at(std::max(0.0, static_cast<double>(k - first) * v * dt_s), &p, &heading);
    // Unwrap: headings keep increasing through the left turns and reset on the straight lines.
    while (heading - prev_heading > M_PI) heading -= 2 * M_PI;
    while (heading - prev_heading < -M_PI) heading += 2 * M_PI;
    prev_heading = heading;
    Waypoint w;
    w.position = Eigen::Vector3d(p.x(), p.y(), o.altitude_m);
    w.yaw = heading;
    wps.push_back(w);
  }
  return PoseSpline::Through(first * dt, dt, wps);
}

}  // namespace

double FastRotationYawOffset(const TrajectoryOptions& o, int64_t t_ns) {
  if (o.fast_rotation_end_ns <= o.fast_rotation_start_ns) return 0.0;
  const double d = static_cast<double>(o.fast_rotation_end_ns - o.fast_rotation_start_ns) * 1e-9;
  const double r = std::min(o.fast_rotation_ramp_s, 0.25 * d);
  const double tau = std::clamp(static_cast<double>(t_ns - o.fast_rotation_start_ns) * 1e-9, 0.0, d);
  // Integral of the rate profile: raised-cosine ramp up over [0, r], constant, ramp down over [d - r, d].
  const auto ramp = [r](double x) { return r > 0 ? 0.5 * (x - r / M_PI * std::sin(M_PI * x / r)) : x; };
  double angle = 0;
  if (tau <= r) {
    angle = ramp(tau);
  } else if (tau <= d - r) {
    angle = 0.5 * r + (tau - r);
  } else {
    angle = (d - r) - ramp(d - tau);
  }
  return o.fast_rotation_rate_rad_s * angle;
}

const char* TrajectoryStyleName(TrajectoryStyle style) {
  for (const auto& s : kStyles)
    if (s.style == style) return s.name;
  return "unknown";
}

Expected<TrajectoryStyle> ParseTrajectoryStyle(const std::string& name) {
  for (const auto& s : kStyles)
    if (name == s.name) return s.style;
  std::string all;
  for (const auto& s : kStyles) all += std::string(all.empty() ? "" : ", ") + s.name;
  return InvalidArgument("unknown trajectory style '" + name + "' (expected one of: " + all + ")");
}

std::vector<std::string> TrajectoryStyleNames() {
  std::vector<std::string> out;
  for (const auto& s : kStyles) out.push_back(s.name);
  return out;
}

Status TrajectoryOptions::Check() const {
  if (end_ns <= start_ns) return InvalidArgument("trajectory end must be after its start");
  if (!(speed_scale > 0)) return InvalidArgument("speed_scale must be positive");
  if (!std::isfinite(fast_rotation_rate_rad_s) || std::abs(fast_rotation_rate_rad_s) > 20 || !(fast_rotation_ramp_s >= 0))
    return InvalidArgument("fast_rotation_rate_rad_s must be in [-20, 20] rad/s and fast_rotation_ramp_s >= 0");
  if (!(altitude_m > 0)) return InvalidArgument("altitude_m must be positive");
  if (!(oblique_deg >= 0 && oblique_deg < 80)) return InvalidArgument("oblique_deg must be in [0, 80)");
  if (!(survey_speed_m_s > 0)) return InvalidArgument("survey_speed_m_s must be positive");
  if (line_spacing_m < 0) return InvalidArgument("line_spacing_m must be >= 0");
  if (!(hfov_deg > 0 && hfov_deg < 180)) return InvalidArgument("hfov_deg must be in (0, 180)");
  return Status::Ok();
}

Expected<PoseSpline> MakeTrajectory(const Scene& scene, const TrajectoryOptions& o) {
  SEMSLAM_RETURN_IF_ERROR(o.Check());
  if (o.style == TrajectoryStyle::kSurveyNadir || o.style == TrajectoryStyle::kSurveyOblique)
    return Survey(scene, o, o.start_ns, o.end_ns);
  return IndoorLoop(scene, o, o.start_ns, o.end_ns);
}

Rigid3d CameraMount(TrajectoryStyle style, double oblique_deg) {
  // Tilt below the body's horizon: 0 = forward camera, 90 deg = nadir.
  double tilt = 0.0;
  if (style == TrajectoryStyle::kSurveyNadir) tilt = M_PI / 2;
  if (style == TrajectoryStyle::kSurveyOblique) tilt = M_PI / 2 - oblique_deg * M_PI / 180;
  const Eigen::Vector3d z_c(std::cos(tilt), 0, -std::sin(tilt));
  const Eigen::Vector3d x_c(0, -1, 0);
  const Eigen::Vector3d y_c = z_c.cross(x_c);
  Eigen::Matrix3d R;
  R.col(0) = x_c, R.col(1) = y_c, R.col(2) = z_c;
  return Rigid3d(Eigen::Quaterniond(R), Eigen::Vector3d(0.03, -0.02, 0.01));
}

}  // namespace semslam::synth
