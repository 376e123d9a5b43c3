#include "semslam/synth/synth.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <nlohmann/json.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/core/timer.h"
#include "semslam/core/trajectory.h"
#include "semslam/io/calibration_io.h"
#include "semslam/io/image_io.h"
#include "semslam/io/imu_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/synth/renderer.h"
#include "synth_objects.h"

namespace semslam::synth {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int64_t kFirstStampNs = 1000000000;

bool IsSurvey(TrajectoryStyle s) { return s == TrajectoryStyle::kSurveyNadir || s == TrajectoryStyle::kSurveyOblique; }

json PoseJson(const Rigid3d& p) {
  const auto& q = p.rotation;
  return json{{"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}},
              {"translation", {p.translation.x(), p.translation.y(), p.translation.z()}}};
}

json BoxJson(const Eigen::AlignedBox3d& b) {
  if (b.isEmpty()) return json(nullptr);
  return json{{"min", {b.min().x(), b.min().y(), b.min().z()}}, {"max", {b.max().x(), b.max().y(), b.max().z()}}};
}

json OptionsJson(const SynthOptions& o) {
  json j;
  j["scene"] = SceneKindName(o.scene);
  j["trajectory"] = o.trajectory;
  j["frames"] = o.frames;
  j["seed"] = o.seed;
  j["width"] = o.width;
  j["height"] = o.height;
  j["fx"] = o.fx, j["fy"] = o.fy, j["cx"] = o.cx, j["cy"] = o.cy;
  j["distortion_model"] = o.distortion_model;
  j["distortion"] = o.distortion;
  j["camera_rate_hz"] = o.camera_rate_hz;
  j["depth_units_per_metre"] = o.depth_units_per_metre;
  j["speed_scale"] = o.speed_scale;
  j["altitude_m"] = o.altitude_m;
  j["oblique_deg"] = o.oblique_deg;
  j["imu"] = {{"rate_hz", o.imu.rate_hz},
              {"noise", o.imu.noise},
              {"gyro_noise_density", o.imu.densities.gyro_noise_density},
              {"gyro_random_walk", o.imu.densities.gyro_random_walk},
              {"accel_noise_density", o.imu.densities.accel_noise_density},
              {"accel_random_walk", o.imu.densities.accel_random_walk},
              {"initial_gyro_bias_sigma", o.imu.initial_gyro_bias_sigma},
              {"initial_accel_bias_sigma", o.imu.initial_accel_bias_sigma},
              {"gravity_m_s2", o.imu.gravity_m_s2}};
  const auto& d = o.depth_noise;
  j["depth_noise"] = {{"enabled", d.enabled},           {"axial_a_m", d.axial_a_m},
                      {"axial_b_per_m", d.axial_b_per_m}, {"axial_z0_m", d.axial_z0_m},
                      {"axial_angle_c", d.axial_angle_c}, {"lateral_sigma_px", d.lateral_sigma_px},
                      {"baseline_m", d.baseline_m},       {"disparity_subpixel", d.disparity_subpixel},
                      {"max_incidence_deg", d.max_incidence_deg}, {"edge_jump_m", d.edge_jump_m},
                      {"edge_dropout_prob", d.edge_dropout_prob}, {"random_dropout_prob", d.random_dropout_prob},
                      {"min_range_m", d.min_range_m},     {"max_range_m", d.max_range_m}};
  j["color_noise"] = {{"enabled", o.color_noise.enabled}, {"sigma", o.color_noise.sigma}};
  j["motion_blur"] = {{"enabled", o.motion_blur}, {"exposure_s", o.exposure_s}, {"samples", o.blur_samples}};
  j["dark"] = {{"start_s", o.dark_start_s}, {"duration_s", o.dark_duration_s}, {"brightness", o.dark_brightness}};
  j["fast_rotation"] = {{"start_s", o.fast_rotation_start_s},
                        {"duration_s", o.fast_rotation_duration_s},
                        {"rate_rad_s", o.fast_rotation_rate_rad_s}};
  j["dynamic_objects"] = o.dynamic_objects;
  j["indoor"] = {{"min_room_size_m", o.indoor.min_room_size_m}, {"max_room_size_m", o.indoor.max_room_size_m},
                 {"min_height_m", o.indoor.min_height_m},       {"max_height_m", o.indoor.max_height_m},
                 {"furniture_ring_m", o.indoor.furniture_ring_m}, {"windows", o.indoor.windows},
                 {"extra_objects", o.indoor.extra_objects},     {"texture_scale_m", o.indoor.texture_scale_m}};
  j["terrain"] = {{"size_m", o.terrain.size_m},           {"cell_m", o.terrain.cell_m},
                  {"hill_height_m", o.terrain.hill_height_m}, {"buildings", o.terrain.buildings},
                  {"trees", o.terrain.trees},             {"texture_scale_m", o.terrain.texture_scale_m}};
  j["geo_reference"] = o.geo_reference;
  if (o.geo_reference)
    j["origin"] = {{"lat_deg", o.origin_lat_deg}, {"lon_deg", o.origin_lon_deg}, {"alt_m", o.origin_alt_m}};
  return j;
}

Expected<TrajectoryStyle> ResolveStyle(const SynthOptions& o) {
  if (o.trajectory == "auto") return o.scene == SceneKind::kTerrain ? TrajectoryStyle::kSurveyNadir : TrajectoryStyle::kHandheld;
  SEMSLAM_ASSIGN_OR_RETURN(const TrajectoryStyle s, ParseTrajectoryStyle(o.trajectory));
  if (o.scene == SceneKind::kTerrain && !IsSurvey(s))
    return InvalidArgument("trajectory '" + o.trajectory + "' is for indoor scenes; the terrain scene takes survey_nadir or survey_oblique");
  if (o.scene == SceneKind::kIndoor && IsSurvey(s))
    return InvalidArgument("trajectory '" + o.trajectory + "' is for the terrain scene; indoor takes handheld, wheeled_*, uav");
  return s;
}

Expected<Camera> MakeCamera(const SynthOptions& o) {
  SEMSLAM_ASSIGN_OR_RETURN(const CameraModel model, ParseCameraModel(o.distortion_model));
  const double f = 525.0 * o.width / 640.0;
  Camera cam = Camera::Pinhole(o.width, o.height, o.fx > 0 ? o.fx : f, o.fy > 0 ? o.fy : f,
                               o.cx >= 0 ? o.cx : (o.width - 1) / 2.0, o.cy >= 0 ? o.cy : (o.height - 1) / 2.0);
  cam.model = model;
  cam.distortion = {};
  if (model != CameraModel::kPinhole) std::copy(o.distortion.begin(), o.distortion.end(), cam.distortion.begin());
  SEMSLAM_RETURN_IF_ERROR(cam.Check());
  return cam;
}

// Refuses to write into a folder holding something other than a previous synth output.
Status PrepareOutputDir(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) return InvalidArgument(dir.string() + ": exists and is not a folder");
    const bool empty = fs::is_empty(dir, ec);
    if (!empty && !fs::exists(dir / "semslam_synth.json"))
      return InvalidArgument(dir.string() + ": folder is not empty and holds no semslam_synth.json; refusing to write into it");
    if (!empty) {
      // A previous run: remove its marker first (so a failure now leaves no complete-looking
      // output), then its per-frame folders.
      fs::remove(dir / "semslam_synth.json", ec);
      for (const char* sub : {"rgb", "depth", "labels", "instances", "depth_exact"}) fs::remove_all(dir / sub, ec);
      if (ec) return IoError(dir.string() + ": cannot clear the previous synth output: " + ec.message());
    }
  }
  for (const char* sub : {"", "rgb", "depth", "labels", "instances"}) SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(dir / sub));
  return Status::Ok();
}

Status WriteList(const fs::path& path, const std::string& what, const std::string& folder,
                 const std::vector<int64_t>& stamps) {
  std::ostringstream s;
  s << "# " << what << "\n# generated by semslam synth\n# timestamp filename\n";
  for (const int64_t t : stamps) s << StampName(t) << ' ' << folder << '/' << StampName(t) << ".png\n";
  return AtomicWriteString(path, s.str());
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

Status WriteImuGroundTruth(const fs::path& path, const std::vector<ImuTruth>& truth) {
  std::ostringstream s;
  s << "#timestamp [ns],p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x,v_y,v_z,bg_x,bg_y,bg_z,ba_x,ba_y,ba_z\n";
  char buf[512];
  for (const ImuTruth& t : truth) {
    const auto& p = t.world_from_imu.translation;
    const auto& q = t.world_from_imu.rotation;
    std::snprintf(buf, sizeof(buf),
                  "%lld,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f,%.9f,%.9f,%.9f,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n",
                  static_cast<long long>(t.t_ns), p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(), t.velocity_world.x(),
                  t.velocity_world.y(), t.velocity_world.z(), t.gyro_bias.x(), t.gyro_bias.y(), t.gyro_bias.z(),
                  t.accel_bias.x(), t.accel_bias.y(), t.accel_bias.z());
    s << buf;
  }
  return AtomicWriteString(path, s.str());
}

// The ENU frame at the origin in ECEF: Geocentric::Forward's M is the rotation from the local
// ENU axes at (lat, lon, h) to ECEF, and the translation is the origin's ECEF position.
// (LocalCartesian::Reverse(0, 0, 0, ..., M) is no substitute: its M maps the ENU frame at a point
// to the ENU frame at the origin, which is the identity at the origin itself.)
Rigid3d EcefFromEnu(double lat_deg, double lon_deg, double alt_m) {
  double X, Y, Z;
  std::vector<double> M(9);
  GeographicLib::Geocentric::WGS84().Forward(lat_deg, lon_deg, alt_m, X, Y, Z, M);
  Eigen::Matrix3d ecef_R_enu;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) ecef_R_enu(r, c) = M[r * 3 + c];
  return Rigid3d(Eigen::Quaterniond(ecef_R_enu), Eigen::Vector3d(X, Y, Z));
}

Status WriteGeo(const fs::path& dir, const SynthOptions& o, const Trajectory& gt) {
  const GeographicLib::LocalCartesian enu(o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m, GeographicLib::Geocentric::WGS84());
  double lat, lon, h;
  const Rigid3d ecef_from_enu = EcefFromEnu(o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m);
  json g;
  g["datum"] = "WGS84";
  g["world_frame"] = "ENU (x east, y north, z up) at the origin";
  g["origin"] = {{"lat_deg", o.origin_lat_deg}, {"lon_deg", o.origin_lon_deg}, {"alt_m", o.origin_alt_m}};
  g["ecef_from_enu"] = PoseJson(ecef_from_enu);
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / "geo.json", g.dump(2) + "\n"));
  SEMSLAM_RETURN_IF_ERROR(io::WriteTrajectory(dir / "groundtruth_ecef.txt", gt.TransformedBy(ecef_from_enu),
                                              io::TrajectoryWriteOptions{io::TrajectoryFormat::kTum, 6, {}}));
  std::ostringstream s;
  s << "# timestamp [s],lat [deg],lon [deg],alt [m] (WGS84 ellipsoidal height of the camera centre)\n";
  char buf[160];
  for (size_t i = 0; i < gt.size(); ++i) {
    const auto& p = gt.pose(i).translation;
    enu.Reverse(p.x(), p.y(), p.z(), lat, lon, h);
    std::snprintf(buf, sizeof(buf), "%s,%.10f,%.10f,%.4f\n", StampName(gt.stamp(i)).c_str(), lat, lon, h);
    s << buf;
  }
  return AtomicWriteString(dir / "geodetic.csv", s.str());
}

}  // namespace

const char* SceneKindName(SceneKind kind) { return kind == SceneKind::kTerrain ? "terrain" : "indoor"; }

Expected<SceneKind> ParseSceneKind(const std::string& name) {
  if (name == "indoor") return SceneKind::kIndoor;
  if (name == "terrain") return SceneKind::kTerrain;
  return InvalidArgument("unknown scene '" + name + "' (expected indoor or terrain)");
}

std::string StampName(int64_t t_ns) {
  const int64_t us = (t_ns + 500) / 1000;
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%lld.%06lld", static_cast<long long>(us / 1000000), static_cast<long long>(us % 1000000));
  return buf;
}

std::string SynthOptionsJson(const SynthOptions& options) { return OptionsJson(options).dump(); }

namespace {

// Bounds on what the options make the generator allocate before it renders the first frame: the
// trajectory and IMU sample vectors grow with the sequence's duration.
constexpr double kMaxDurationS = 1e6;          // frames / camera rate (11.6 days)
constexpr double kMaxImuSamples = 100'000'000;  // duration x IMU rate
constexpr double kMaxPixelValue = 1e6;         // |fx|, |fy|, |cx|, |cy|

Status CheckSequenceSize(const SynthOptions& o) {
  const double duration_s = o.frames / o.camera_rate_hz;
  if (!(duration_s <= kMaxDurationS))
    return InvalidArgument("--frames " + std::to_string(o.frames) + " at --camera_rate_hz " + Num(o.camera_rate_hz) +
                           " last " + Num(duration_s) + " s, more than the limit of " + Num(kMaxDurationS) + " s");
  if (!(o.imu.rate_hz > 0)) return Status::Ok();  // ImuSynthOptions::Check names the rate
  const double imu_samples = (duration_s + 0.2) * o.imu.rate_hz;
  if (!(imu_samples <= kMaxImuSamples))
    return InvalidArgument("--imu_rate_hz " + Num(o.imu.rate_hz) + " over the " + Num(duration_s) + " s of --frames " +
                           std::to_string(o.frames) + " gives " + Num(imu_samples) +
                           " IMU samples, more than the limit of " + Num(kMaxImuSamples));
  return Status::Ok();
}

}  // namespace

Status SynthOptions::Check() const {
  if (out_dir.empty()) return InvalidArgument("--out is required (the output folder)");
  if (frames < 1 || frames > 1000000) return InvalidArgument("--frames must be in [1, 1000000], got " + std::to_string(frames));
  if (width < 8 || height < 8 || width > 8192 || height > 8192)
    return InvalidArgument("image size (--width x --height) must be in [8, 8192] pixels, got " + std::to_string(width) +
                           "x" + std::to_string(height));
  if (!(camera_rate_hz > 0 && camera_rate_hz <= 1000)) return InvalidArgument("--camera_rate_hz must be in (0, 1000] Hz");
  SEMSLAM_RETURN_IF_ERROR(CheckSequenceSize(*this));
  for (const auto& [name, v] : {std::pair<const char*, double>{"--fx", fx}, {"--fy", fy}, {"--cx", cx}, {"--cy", cy}})
    if (!(std::abs(v) <= kMaxPixelValue))
      return InvalidArgument(std::string(name) + " must be a finite number of at most " + Num(kMaxPixelValue) +
                             " pixels in magnitude, got " + Num(v));
  if (depth_units_per_metre < 0) return InvalidArgument("depth_units_per_metre must be >= 0 (0 = automatic)");
  if (!(speed_scale > 0 && speed_scale <= 10)) return InvalidArgument("speed_scale must be in (0, 10]");
  if (blur_samples < 1 || blur_samples > 64) return InvalidArgument("blur_samples must be in [1, 64]");
  if (dynamic_objects < 0 || dynamic_objects > 2) return InvalidArgument("--dynamic_objects must be 0, 1 or 2");
  if (dynamic_objects > 0 && scene != SceneKind::kIndoor)
    return InvalidArgument("--dynamic_objects moves indoor objects; the terrain scene has none");
  if (!(exposure_s > 0 && exposure_s < 1)) return InvalidArgument("exposure_s must be in (0, 1)");
  if (!(dark_start_s >= 0 && dark_duration_s >= 0) || !std::isfinite(dark_start_s) || !std::isfinite(dark_duration_s))
    return InvalidArgument("--dark_start_s and --dark_duration_s must be finite and >= 0");
  if (!(dark_brightness >= 0 && dark_brightness <= 1)) return InvalidArgument("dark_brightness must be in [0, 1]");
  if (!(fast_rotation_start_s >= 0 && fast_rotation_duration_s >= 0 && fast_rotation_start_s <= 1e6 &&
        fast_rotation_duration_s <= 1e6))
    return InvalidArgument("--fast_rotation_start_s and --fast_rotation_duration_s must be in [0, 1e6] s");
  if (!(std::abs(fast_rotation_rate_rad_s) <= 20)) return InvalidArgument("--fast_rotation_rate_rad_s must be in [-20, 20]");
  if (fast_rotation_duration_s > 0 && scene != SceneKind::kIndoor)
    return InvalidArgument("--fast_rotation_duration_s turns the indoor camera paths; the terrain surveys have none");
  if (!(origin_lat_deg >= -90 && origin_lat_deg <= 90 && origin_lon_deg >= -180 && origin_lon_deg <= 360))
    return InvalidArgument("geo origin latitude must be in [-90, 90] and longitude in [-180, 360]");
  SEMSLAM_RETURN_IF_ERROR(ResolveStyle(*this).status());
  if (geo_reference && scene != SceneKind::kTerrain)
    return InvalidArgument("--geo geo-references the terrain scene's local ENU frame; the indoor scene has no "
                           "geographic frame (pass --scene terrain, or leave out --geo)");
  SEMSLAM_RETURN_IF_ERROR(MakeCamera(*this).status());
  SEMSLAM_RETURN_IF_ERROR(imu.Check());
  SEMSLAM_RETURN_IF_ERROR(depth_noise.Check());
  SEMSLAM_RETURN_IF_ERROR(color_noise.Check());
  SEMSLAM_RETURN_IF_ERROR(indoor.Check());
  SEMSLAM_RETURN_IF_ERROR(terrain.Check());
  TrajectoryOptions t;
  t.altitude_m = altitude_m;
  t.oblique_deg = oblique_deg;
  t.speed_scale = speed_scale;
  return t.Check();
}

Rigid3d SynthSetup::WorldFromCam(int64_t t_ns) const { return spline.Evaluate(t_ns).world_from_body * imu_from_cam; }

double SynthSetup::SequenceFraction(int64_t t_ns) const {
  const int64_t span = frame_stamps_ns.back() - frame_stamps_ns.front();
  return span > 0 ? static_cast<double>(t_ns - frame_stamps_ns.front()) / static_cast<double>(span) : 0.0;
}

Rigid3d MovingObject::WorldFromObject(double u) const {
  const double s = back_and_forth ? 1.0 - std::abs(2.0 * u - 1.0) : u;
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), from + s * (to - from));
}

OrientedBox3 MovingObject::BoxAt(double u) const {
  OrientedBox3 b;
  b.center = WorldFromObject(u) * local.bounds.center();
  b.size = local.bounds.sizes();
  b.yaw = yaw;
  return b;
}

namespace {

// A straight floor path along one of the free space's four edges, `inset` inside it (negative:
// outside), `margin` short of the edge's ends (length > 0: that long, centred on the edge).
void MovingPathOnEdge(const Eigen::AlignedBox3d& free, int edge, double inset, double margin, double length,
                      Eigen::Vector3d* from, Eigen::Vector3d* to) {
  const Eigen::Vector3d lo = free.min(), hi = free.max();
  const bool along_x = edge < 2;
  const double fixed = edge == 0 ? lo.y() + inset : edge == 1 ? hi.y() - inset : edge == 2 ? lo.x() + inset : hi.x() - inset;
  double a = (along_x ? lo.x() : lo.y()) + margin, b = (along_x ? hi.x() : hi.y()) - margin;
  if (length > 0) {
    const double mid = 0.5 * (a + b);
    a = mid - 0.5 * length, b = mid + 0.5 * length;
  }
  *from = along_x ? Eigen::Vector3d(a, fixed, 0) : Eigen::Vector3d(fixed, a, 0);
  *to = along_x ? Eigen::Vector3d(b, fixed, 0) : Eigen::Vector3d(fixed, b, 0);
}

// Puts `m` on the edge path (of `edges`) whose closest approach to the camera, frame by frame
// at the same time, is largest (so the camera does not walk into it); returns the edge.
int PlaceMovingPath(const SynthSetup& s, const std::vector<int>& edges, double inset, double margin, double length,
                    MovingObject* m) {
  int best_edge = edges.front();
  double best = -1;
  for (const int e : edges) {
    MovingPathOnEdge(s.scene.free_space, e, inset, margin, length, &m->from, &m->to);
    double closest = 1e9;
    for (const int64_t t : s.frame_stamps_ns) {
      const Eigen::Vector3d c = s.WorldFromCam(t).translation, p = m->WorldFromObject(s.SequenceFraction(t)).translation;
      closest = std::min(closest, (c - p).head<2>().norm());
    }
    if (closest > best) best = closest, best_edge = e;
  }
  MovingPathOnEdge(s.scene.free_space, best_edge, inset, margin, length, &m->from, &m->to);
  return best_edge;
}

// The moving objects of SynthOptions::dynamic_objects, added to the scene as objects without
// faces (their faces are rendered per frame, moved).
void AddMovingObjects(int count, SynthSetup* s) {
  namespace L = semslam::indoor;
  const auto add = [&](uint16_t label, const std::string& name, const Material& m) -> MovingObject& {
    MovingObject mo;
    mo.instance = AddObject(&s->scene, label, name);
    mo.local.light_dir_world = s->scene.light_dir_world;
    mo.local.ambient = s->scene.ambient;
    mo.local.materials.push_back(m);
    s->moving.push_back(std::move(mo));
    return s->moving.back();
  };
  Material fabric;
  fabric.pattern = Pattern::kFabric;
  fabric.base = {0.25f, 0.3f, 0.55f};
  fabric.scale_m = 0.015f;
  fabric.seed = 91;
  MovingObject& person = add(L::kPerson, "person", fabric);
  const FaceTag pt{0, L::kPerson, person.instance};
  AddBox(&person.local, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0.875)),
         Eigen::Vector3d(0.25, 0.15, 0.875), pt);
  person.back_and_forth = true;
  const int person_edge = PlaceMovingPath(*s, {0, 1, 2, 3}, 0.2, 0.3, 0, &person);
  if (count < 2) return;
  Material wood;
  wood.pattern = Pattern::kWood;
  wood.base = {0.55f, 0.38f, 0.22f};
  wood.accent = {0.25f, 0.17f, 0.1f};
  wood.scale_m = 0.02f;
  wood.seed = 92;
  MovingObject& chair = add(L::kChair, "chair", wood);
  const FaceTag ct{0, L::kChair, chair.instance};
  const double sw = 0.44, sh = 0.45;
  for (int i = 0; i < 4; ++i)
    AddBox(&chair.local,
           Rigid3d(Eigen::Quaterniond::Identity(),
                   Eigen::Vector3d((i & 1 ? 1 : -1) * (sw / 2 - 0.03), (i & 2 ? 1 : -1) * (sw / 2 - 0.03), sh / 2)),
           Eigen::Vector3d(0.02, 0.02, sh / 2), ct);
  AddBox(&chair.local, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, sh + 0.025)),
         Eigen::Vector3d(sw / 2, sw / 2, 0.025), ct);
  AddBox(&chair.local, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, -sw / 2 + 0.02, sh + 0.45)),
         Eigen::Vector3d(sw / 2, 0.02, 0.2), ct);
  chair.yaw = 0.3;
  std::vector<int> other_edges;
  for (int e = 0; e < 4; ++e)
    if (e != person_edge) other_edges.push_back(e);
  PlaceMovingPath(*s, other_edges, 0.4, 0, 1.0, &chair);
}

}  // namespace

Expected<SynthSetup> PrepareSynth(const SynthOptions& o) {
  SEMSLAM_RETURN_IF_ERROR(o.Check());
  SynthSetup s;
  SEMSLAM_ASSIGN_OR_RETURN(s.style, ResolveStyle(o));
  SEMSLAM_ASSIGN_OR_RETURN(s.camera, MakeCamera(o));
  if (o.scene == SceneKind::kIndoor) {
    SEMSLAM_ASSIGN_OR_RETURN(s.scene, BuildIndoorScene(o.indoor, o.seed));
  } else {
    SEMSLAM_ASSIGN_OR_RETURN(s.scene, BuildTerrainScene(o.terrain, o.seed));
    if (o.altitude_m < s.scene.bounds.max().z() + 5)
      return InvalidArgument("altitude_m " + Num(o.altitude_m) + " is below the terrain's highest point + 5 m (" +
                             Num(s.scene.bounds.max().z() + 5) + " m)");
  }
  s.depth_units_per_metre = o.depth_units_per_metre > 0 ? o.depth_units_per_metre : (o.scene == SceneKind::kTerrain ? 200.0 : 5000.0);
  s.frame_stamps_ns.resize(o.frames);
  for (int i = 0; i < o.frames; ++i)
    s.frame_stamps_ns[i] = kFirstStampNs + std::llround(i * 1e6 / o.camera_rate_hz) * 1000;
  const int64_t margin = 200000000;
  TrajectoryOptions t;
  t.style = s.style;
  t.start_ns = s.frame_stamps_ns.front() - margin;
  t.end_ns = s.frame_stamps_ns.back() + margin;
  t.seed = o.seed;
  t.speed_scale = o.speed_scale;
  t.altitude_m = o.altitude_m;
  t.oblique_deg = o.oblique_deg;
  if (o.fast_rotation_duration_s > 0) {
    t.fast_rotation_start_ns = s.frame_stamps_ns.front() + std::llround(o.fast_rotation_start_s * 1e9);
    t.fast_rotation_end_ns = t.fast_rotation_start_ns + std::llround(o.fast_rotation_duration_s * 1e9);
    t.fast_rotation_rate_rad_s = o.fast_rotation_rate_rad_s;
  }
  t.hfov_deg = 2 * std::atan(0.5 * s.camera.width / s.camera.fx) * 180 / M_PI;
  SEMSLAM_ASSIGN_OR_RETURN(s.spline, MakeTrajectory(s.scene, t));
  s.imu_from_cam = CameraMount(s.style, o.oblique_deg);
  s.imu_stamps_ns = ImuStamps(kFirstStampNs, s.frame_stamps_ns.front() - 100000000, s.frame_stamps_ns.back() + 100000000, o.imu.rate_hz);
  if (o.dynamic_objects > 0) {
    AddMovingObjects(o.dynamic_objects, &s);
    for (MovingObject& m : s.moving) {
      UpdateBounds(&m.local);
      SceneObject& so = s.scene.objects[m.instance - 1];
      so.yaw = m.yaw;
      so.box = m.BoxAt(0);
      for (const double u : {0.0, 0.5, 1.0})
        for (const Eigen::Vector3d& v : m.local.vertices) so.bounds.extend(m.WorldFromObject(u) * v);
    }
  }
  return s;
}

namespace {

// labels.csv, calibration.yaml, scene_mesh.ply, groundtruth.txt, the image lists, the IMU files
// and (terrain with --geo) the geo-reference; *gt and *imu get what was written.
Status WriteStaticFiles(const SynthOptions& o, const SynthSetup& s, const LabelSet& labels, Trajectory* gt,
                        SynthesizedImu* imu) {
  const fs::path& dir = o.out_dir;
  SEMSLAM_RETURN_IF_ERROR(labels.WriteCsv(dir / "labels.csv"));
  io::Calibration calib;
  calib.camera = s.camera;
  calib.depth_units_per_metre = s.depth_units_per_metre;
  calib.imu_from_cam = s.imu_from_cam;
  calib.imu_noise = o.imu.densities;
  calib.camera_rate_hz = o.camera_rate_hz;
  calib.imu_rate_hz = o.imu.rate_hz;
  SEMSLAM_RETURN_IF_ERROR(io::WriteCalibrationYaml(dir / "calibration.yaml", calib));
  SEMSLAM_RETURN_IF_ERROR(io::WritePly(dir / "scene_mesh.ply", SceneToMesh(s.scene)));

  for (const int64_t t : s.frame_stamps_ns) SEMSLAM_RETURN_IF_ERROR(gt->Append(t, s.WorldFromCam(t)));
  SEMSLAM_RETURN_IF_ERROR(
      io::WriteTrajectory(dir / "groundtruth.txt", *gt, io::TrajectoryWriteOptions{io::TrajectoryFormat::kTum, 6, {}}));
  SEMSLAM_RETURN_IF_ERROR(WriteList(dir / "rgb.txt", "color images", "rgb", s.frame_stamps_ns));
  SEMSLAM_RETURN_IF_ERROR(WriteList(dir / "depth.txt", "depth maps", "depth", s.frame_stamps_ns));
  *imu = SynthesizeImu(s.spline, s.imu_stamps_ns, o.imu, o.seed);
  SEMSLAM_RETURN_IF_ERROR(io::WriteImuCsv(dir / "imu.csv", imu->samples));
  SEMSLAM_RETURN_IF_ERROR(WriteImuGroundTruth(dir / "imu_groundtruth.csv", imu->truth));
  if (o.scene == SceneKind::kTerrain && o.geo_reference) SEMSLAM_RETURN_IF_ERROR(WriteGeo(dir, o, *gt));
  return Status::Ok();
}

// Frame buffers recycled across frames and threads (fresh large buffers cost page faults).
class FramePool {
 public:
  std::unique_ptr<RenderedFrame> Acquire() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pool_.empty()) return std::make_unique<RenderedFrame>();
    auto f = std::move(pool_.back());
    pool_.pop_back();
    return f;
  }
  void Release(std::unique_ptr<RenderedFrame> f) {
    std::lock_guard<std::mutex> lock(mutex_);
    pool_.push_back(std::move(f));
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<RenderedFrame>> pool_;
};

// What every frame needs: the options, the setup and a renderer of its scene.
struct FrameContext {
  const SynthOptions& o;
  const SynthSetup& s;
  const Renderer& renderer;
  const RenderCamera& rcam;
  RenderOptions ropt;
  std::vector<std::vector<uint32_t>>* instance_pixels;  // per frame (the object ground truth)
};

// The moving objects at stamp t rendered on their own and drawn over `f` where they are nearer.
void CompositeMovingObjects(const FrameContext& c, int64_t t, RenderedFrame* f) {
  Scene moved;
  moved.light_dir_world = c.s.scene.light_dir_world;
  moved.ambient = c.s.scene.ambient;
  const double u = c.s.SequenceFraction(t);
  for (const MovingObject& m : c.s.moving) {
    const Rigid3d pose = m.WorldFromObject(u);
    const uint32_t v0 = static_cast<uint32_t>(moved.vertices.size());
    const uint32_t m0 = static_cast<uint32_t>(moved.materials.size());
    for (const Eigen::Vector3d& v : m.local.vertices) moved.vertices.push_back(pose * v);
    for (const auto& face : m.local.faces) moved.faces.push_back({face[0] + v0, face[1] + v0, face[2] + v0});
    moved.face_labels.insert(moved.face_labels.end(), m.local.face_labels.begin(), m.local.face_labels.end());
    moved.face_instances.insert(moved.face_instances.end(), m.local.face_instances.begin(), m.local.face_instances.end());
    for (const uint32_t fm : m.local.face_materials) moved.face_materials.push_back(fm + m0);
    moved.materials.insert(moved.materials.end(), m.local.materials.begin(), m.local.materials.end());
  }
  UpdateBounds(&moved);
  const Renderer renderer(moved);
  const RenderedFrame g = renderer.Render(c.rcam, c.s.WorldFromCam(t), c.ropt);
  for (int y = 0; y < f->depth.height(); ++y)
    for (int x = 0; x < f->depth.width(); ++x) {
      const float d = g.depth.at(x, y);
      if (!(d > 0) || (f->depth.at(x, y) > 0 && f->depth.at(x, y) <= d)) continue;
      f->depth.at(x, y) = d;
      for (int k = 0; k < 3; ++k) f->color.at(x, y, k) = g.color.at(x, y, k);
      f->labels.at(x, y) = g.labels.at(x, y);
      f->instances.at(x, y) = g.instances.at(x, y);
      f->faces.at(x, y) = kNoFace;
      if (!g.cos_incidence.empty()) f->cos_incidence.at(x, y) = g.cos_incidence.at(x, y);
    }
}

// Frame i: rendered (motion blur, colour and depth noise as configured) into *f and written as
// rgb/, depth/, labels/, instances/ (and depth_exact/ for terrain); *render_ms gets the time before
// the writes.
Status SynthesizeFrame(const FrameContext& c, size_t i, RenderedFrame* frame, double* render_ms) {
  const SynthOptions& o = c.o;
  const int64_t t = c.s.frame_stamps_ns[i];
  Stopwatch watch;
  RenderedFrame& f = *frame;
  c.renderer.RenderInto(c.rcam, c.s.WorldFromCam(t), c.ropt, &f);
  if (!c.s.moving.empty()) CompositeMovingObjects(c, t, &f);
  if (o.motion_blur && o.blur_samples > 1) {
    std::vector<uint32_t> acc(f.color.buffer().size(), 0);
    RenderOptions copt;
    for (int k = 0; k < o.blur_samples; ++k) {
      const double off = o.exposure_s * (static_cast<double>(k) / (o.blur_samples - 1) - 0.5);
      const RenderedFrame g = c.renderer.Render(c.rcam, c.s.WorldFromCam(t + std::llround(off * 1e9)), copt);
      for (size_t p = 0; p < acc.size(); ++p) acc[p] += g.color.buffer()[p];
    }
    for (size_t p = 0; p < acc.size(); ++p)
      f.color.buffer()[p] = static_cast<uint8_t>((acc[p] + o.blur_samples / 2) / o.blur_samples);
  }
  const double since_first_s = static_cast<double>(t - c.s.frame_stamps_ns.front()) * 1e-9;
  if (o.dark_duration_s > 0 && since_first_s >= o.dark_start_s && since_first_s < o.dark_start_s + o.dark_duration_s)
    for (uint8_t& v : f.color.buffer()) v = static_cast<uint8_t>(std::lround(v * o.dark_brightness));
  if (o.color_noise.enabled) ApplyColorNoise(&f.color, o.color_noise, o.seed, i);
  DepthImage noisy;
  if (o.depth_noise.enabled) noisy = ApplyDepthNoise(f.depth, f.cos_incidence, c.s.camera, o.depth_noise, o.seed, i);
  const DepthImage& depth = o.depth_noise.enabled ? noisy : f.depth;
  *render_ms = watch.ElapsedMs();
  const fs::path& dir = o.out_dir;
  const std::string name = StampName(t) + ".png";
  SEMSLAM_RETURN_IF_ERROR(io::WriteColorImage(dir / "rgb" / name, f.color));
  SEMSLAM_RETURN_IF_ERROR(io::WriteDepthPng(dir / "depth" / name, depth, c.s.depth_units_per_metre));
  SEMSLAM_RETURN_IF_ERROR(io::WriteLabelPng(dir / "labels" / name, f.labels));
  SEMSLAM_RETURN_IF_ERROR(io::WriteLabelPng(dir / "instances" / name, f.instances));
  (*c.instance_pixels)[i] = internal::CountInstancePixels(f.instances, c.s.scene.objects.size());
  if (o.scene == SceneKind::kTerrain)
    SEMSLAM_RETURN_IF_ERROR(io::WriteFloatPfm(dir / "depth_exact" / (StampName(t) + ".pfm"), depth));
  return Status::Ok();
}

// Every frame, in parallel; stops at the first error or when the progress callback cancels.
// Returns the render time of each frame; *instance_pixels gets each frame's pixels per instance.
Expected<std::vector<double>> SynthesizeFrames(const SynthOptions& o, const SynthSetup& s,
                                               std::vector<std::vector<uint32_t>>* instance_pixels) {
  const Renderer renderer(s.scene);
  const RenderCamera rcam(s.camera);
  instance_pixels->assign(s.frame_stamps_ns.size(), {});
  FrameContext context{o, s, renderer, rcam, RenderOptions(), instance_pixels};
  context.ropt.incidence = o.depth_noise.enabled;
  Progress progress("synth frames", s.frame_stamps_ns.size(), o.progress ? o.progress : SilentProgress());
  std::atomic<bool> stop{false};
  std::mutex error_mutex;
  Status first_error;
  std::vector<double> render_ms(s.frame_stamps_ns.size(), 0.0);
  FramePool pool;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, s.frame_stamps_ns.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      if (stop.load()) return;
      std::unique_ptr<RenderedFrame> frame = pool.Acquire();
      const Status st = SynthesizeFrame(context, i, frame.get(), &render_ms[i]);
      pool.Release(std::move(frame));
      if (!st.ok()) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (first_error.ok()) first_error = st;
        stop = true;
        return;
      }
      if (!progress.Step()) stop = true;
    }
  });
  if (!first_error.ok()) return first_error;
  if (progress.cancelled()) return Status(StatusCode::kCancelled, "synth cancelled after " + std::to_string(progress.done()) + " frames");
  return render_ms;
}

// semslam_synth.json: the generator's metadata (stamps, rates, camera, scene summary, files).
json MetadataJson(const SynthOptions& o, const SynthSetup& s, const SynthSummary& sum) {
  const bool terrain = o.scene == SceneKind::kTerrain;
  json j;
  j["generator"] = "semslam synth";
  j["format_version"] = 1;
  j["seed"] = o.seed;
  j["scene"] = sum.scene;
  j["trajectory"] = sum.trajectory;
  j["frames"] = sum.frames;
  j["imu_samples"] = sum.imu_samples;
  j["first_stamp_ns"] = s.frame_stamps_ns.front();
  j["last_stamp_ns"] = s.frame_stamps_ns.back();
  j["camera_rate_hz"] = o.camera_rate_hz;
  j["imu_rate_hz"] = o.imu.rate_hz;
  j["depth_units_per_metre"] = s.depth_units_per_metre;
  j["world_frame"] = terrain ? "local ENU, z up, metres" : "room corner at the origin, z up, metres";
  j["gravity_world"] = {0.0, 0.0, -o.imu.gravity_m_s2};
  j["imu_from_cam"] = PoseJson(s.imu_from_cam);
  j["camera"] = {{"model", CameraModelName(s.camera.model)}, {"width", s.camera.width}, {"height", s.camera.height},
                 {"fx", s.camera.fx}, {"fy", s.camera.fy}, {"cx", s.camera.cx}, {"cy", s.camera.cy},
                 {"distortion", s.camera.distortion}};
  j["options"] = OptionsJson(o);
  json objs = json::array();
  for (const auto& ob : s.scene.objects)
    objs.push_back({{"instance", ob.instance}, {"label", ob.label}, {"name", ob.name}, {"bounds", BoxJson(ob.bounds)},
                    {"yaw", ob.yaw}});
  j["scene_summary"] = {{"triangles", sum.triangles}, {"objects", objs}, {"classes", sum.classes},
                        {"bounds", BoxJson(s.scene.bounds)}, {"free_space", BoxJson(s.scene.free_space)},
                        {"path_length_m", sum.path_length_m}, {"duration_s", sum.duration_s}};
  json files = {{"rgb", "rgb.txt"}, {"depth", "depth.txt"}, {"groundtruth", "groundtruth.txt"},
                {"labels", "labels/"}, {"instances", "instances/"}, {"imu", "imu.csv"},
                {"imu_groundtruth", "imu_groundtruth.csv"}, {"mesh", "scene_mesh.ply"}, {"label_set", "labels.csv"},
                {"calibration", "calibration.yaml"}, {"gt_objects", "gt_objects.json"},
                {"gt_tracks", "gt_tracks.txt"}};
  if (terrain) files["depth_exact"] = "depth_exact/";
  if (terrain && o.geo_reference) files["geo"] = "geo.json";
  j["files"] = files;
  return j;
}

}  // namespace

Expected<SynthSummary> RunSynth(const SynthOptions& o) {
  Stopwatch total;
  SEMSLAM_ASSIGN_OR_RETURN(SynthSetup s, PrepareSynth(o));
  const fs::path& dir = o.out_dir;
  SEMSLAM_RETURN_IF_ERROR(PrepareOutputDir(dir));
  if (o.scene == SceneKind::kTerrain) SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(dir / "depth_exact"));

  // Static files, then the frames.
  const LabelSet labels = IndoorLabelSet();
  Trajectory gt;
  SynthesizedImu imu;
  SEMSLAM_RETURN_IF_ERROR(WriteStaticFiles(o, s, labels, &gt, &imu));
  std::vector<std::vector<uint32_t>> instance_pixels;
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<double> render_ms, SynthesizeFrames(o, s, &instance_pixels));
  std::map<uint32_t, std::vector<OrientedBox3>> moving_boxes;
  for (const MovingObject& m : s.moving)
    for (const int64_t t : s.frame_stamps_ns) moving_boxes[m.instance].push_back(m.BoxAt(s.SequenceFraction(t)));
  SEMSLAM_RETURN_IF_ERROR(internal::WriteObjectGroundTruth(dir, s.scene, labels, s.frame_stamps_ns, instance_pixels,
                                                           internal::GroundTruthMinPixels(s.camera), moving_boxes));

  // Summary and the layout marker, last.
  SynthSummary sum;
  sum.out_dir = dir;
  sum.frames = s.frame_stamps_ns.size();
  sum.imu_samples = imu.samples.size();
  sum.triangles = s.scene.num_faces();
  sum.objects = s.scene.objects.size();
  std::set<uint16_t> ids(s.scene.face_labels.begin(), s.scene.face_labels.end());
  for (uint16_t id : ids)
    if (const LabelInfo* l = labels.FindById(id)) sum.classes.push_back(l->name);
  sum.scene = SceneKindName(o.scene);
  sum.trajectory = TrajectoryStyleName(s.style);
  sum.duration_s = gt.DurationSeconds();
  sum.path_length_m = gt.PathLength();
  sum.render_ms_median = SummarizeDurations(render_ms).median_ms;
  sum.camera = s.camera;
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / "semslam_synth.json", MetadataJson(o, s, sum).dump(2) + "\n"));
  sum.total_s = total.ElapsedSeconds();
  return sum;
}

}  // namespace semslam::synth
