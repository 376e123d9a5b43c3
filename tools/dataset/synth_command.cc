// `dataset synth`: CLI11 -> synth::SynthOptions -> pipeline::RunSynthTool -> exit code.
#include "synth_command.h"

#include <memory>
#include <string>

#include "semslam/core/progress.h"
#include "semslam/pipeline/dataset_tool.h"
#include "semslam/synth/synth.h"

namespace semslam::tools {
namespace {

struct SynthCli {
  synth::SynthOptions o;
  pipeline::ToolContext context;
  std::string out;
  std::string scene;
  std::vector<double> distortion;
  bool no_imu_noise = false;
  bool quiet_progress = false;
};

std::string StyleList() {
  std::string s = "auto";
  for (const auto& n : synth::TrajectoryStyleNames()) s += ", " + n;
  return s;
}

int Run(SynthCli& c) {
  c.o.out_dir = c.out;
  auto kind = synth::ParseSceneKind(c.scene);
  if (!kind.ok()) return ReportStatus("dataset synth", kind.status());
  c.o.scene = *kind;
  if (!c.distortion.empty()) {
    if (c.distortion.size() != 4)
      return ReportStatus("dataset synth", InvalidArgument("--distortion takes 4 numbers (radtan: k1 k2 p1 p2; equidistant: k1..k4)"));
    for (int i = 0; i < 4; ++i) c.o.distortion[i] = c.distortion[i];
    if (c.o.distortion_model == "pinhole") c.o.distortion_model = "radtan";
  }
  if (c.no_imu_noise) c.o.imu.noise = false;
  if (c.quiet_progress) c.o.progress = SilentProgress();
  return ReportStatus("dataset synth", pipeline::RunSynthTool(c.o, c.context).status());
}

}  // namespace

Status AddSynthSubcommand(CLI::App& app, const ToolMain& tool, std::function<int()>* run) {
  auto cli = std::make_shared<SynthCli>();
  synth::SynthOptions& o = cli->o;
  cli->context = tool.context();
  if (tool.context().tool == "dataset synth") SEMSLAM_RETURN_IF_ERROR(tool.PreloadConfig(&o));
  cli->out = o.out_dir.string();
  cli->scene = synth::SceneKindName(o.scene);
  CLI::App* cmd = app.add_subcommand(
      "synth", "generate a synthetic RGB-D + IMU sequence with exact ground truth (docs/synth.md)");
  cmd->add_option("--out", cli->out, "output folder (created; refuses a non-empty folder that is not a synth output)")
      ->required(o.out_dir.empty());
  cmd->add_option("--frames", o.frames, "number of camera frames")->capture_default_str();
  cmd->add_option("--seed", o.seed, "random seed (scene, trajectory, noise)")->capture_default_str();
  cmd->add_option("--scene", cli->scene, "indoor or terrain")->capture_default_str();
  cmd->add_option("--trajectory", o.trajectory, StyleList())->capture_default_str();
  cmd->add_option("--width", o.width, "image width")->capture_default_str();
  cmd->add_option("--height", o.height, "image height")->capture_default_str();
  cmd->add_option("--fx", o.fx, "focal length x in pixels (<= 0: 525 * width / 640)")->capture_default_str();
  cmd->add_option("--fy", o.fy, "focal length y in pixels (<= 0: as fx default)")->capture_default_str();
  cmd->add_option("--cx", o.cx, "principal point x (< 0: (width - 1) / 2)")->capture_default_str();
  cmd->add_option("--cy", o.cy, "principal point y (< 0: (height - 1) / 2)")->capture_default_str();
  cmd->add_option("--distortion_model", o.distortion_model, "pinhole, radtan or equidistant")->capture_default_str();
  cmd->add_option("--distortion", cli->distortion, "4 distortion coefficients (radtan k1 k2 p1 p2 / equidistant k1..k4)")
      ->expected(4);
  cmd->add_option("--camera_rate_hz", o.camera_rate_hz, "camera rate in Hz")->capture_default_str();
  cmd->add_option("--imu_rate_hz", o.imu.rate_hz, "IMU rate in Hz")->capture_default_str();
  cmd->add_flag("--no_imu_noise", cli->no_imu_noise, "noise-free IMU (no white noise, no biases)");
  cmd->add_option("--gyro_noise_density", o.imu.densities.gyro_noise_density, "rad/s/sqrt(Hz)")->capture_default_str();
  cmd->add_option("--gyro_random_walk", o.imu.densities.gyro_random_walk, "rad/s^2/sqrt(Hz)")->capture_default_str();
  cmd->add_option("--accel_noise_density", o.imu.densities.accel_noise_density, "m/s^2/sqrt(Hz)")->capture_default_str();
  cmd->add_option("--accel_random_walk", o.imu.densities.accel_random_walk, "m/s^3/sqrt(Hz)")->capture_default_str();
  cmd->add_flag("--depth_noise", o.depth_noise.enabled, "Kinect/RealSense-like depth noise and dropouts");
  cmd->add_option("--depth_max_range_m", o.depth_noise.max_range_m, "depth noise: invalid beyond this range (m)")
      ->capture_default_str();
  cmd->add_flag("--color_noise", o.color_noise.enabled, "Gaussian colour noise");
  cmd->add_option("--color_noise_sigma", o.color_noise.sigma, "colour noise sigma (8-bit units)")->capture_default_str();
  cmd->add_flag("--motion_blur", o.motion_blur, "average renders over the exposure time (colour only)");
  cmd->add_option("--dark_start_s", o.dark_start_s, "a dark stretch (lights out: colour at --dark_brightness, "
                  "depth and IMU unaffected) from this many seconds after the first frame")->capture_default_str();
  cmd->add_option("--dark_duration_s", o.dark_duration_s, "length of the dark stretch (0: none)")->capture_default_str();
  cmd->add_option("--dark_brightness", o.dark_brightness, "brightness factor of the dark frames")->capture_default_str();
  cmd->add_option("--fast_rotation_start_s", o.fast_rotation_start_s,
                  "a fast turn about the vertical (indoor) from this many seconds after the first frame")
      ->capture_default_str();
  cmd->add_option("--fast_rotation_duration_s", o.fast_rotation_duration_s,
                  "length of the fast turn, raised-cosine ramps of 0.5 s included (0: none)")
      ->capture_default_str();
  cmd->add_option("--fast_rotation_rate_rad_s", o.fast_rotation_rate_rad_s,
                  "yaw rate of the fast turn on top of the trajectory's own (rad/s)")
      ->capture_default_str();
  cmd->add_option("--dynamic_objects", o.dynamic_objects,
                  "indoor moving objects: 1 = a walking person-sized box, 2 = also a pushed chair (gt_tracks.txt)")
      ->capture_default_str();
  cmd->add_option("--exposure_s", o.exposure_s, "exposure time for motion blur (s)")->capture_default_str();
  cmd->add_option("--depth_units_per_metre", o.depth_units_per_metre, "depth PNG units per metre (0: 5000 indoor, 200 terrain)")
      ->capture_default_str();
  cmd->add_option("--speed_scale", o.speed_scale, "multiplies the trajectory style's speed")->capture_default_str();
  cmd->add_option("--altitude_m", o.altitude_m, "survey altitude above z = 0 (m, terrain)")->capture_default_str();
  cmd->add_option("--terrain_relief_m", o.terrain.hill_height_m, "terrain: peak-to-valley scale of the hills (m)")
      ->capture_default_str();
  cmd->add_option("--oblique_deg", o.oblique_deg, "survey_oblique camera tilt from nadir (deg)")->capture_default_str();
  cmd->add_flag("--geo", o.geo_reference, "terrain: geo-reference the ENU frame (writes geo.json, ECEF and WGS84 poses)");
  cmd->add_option("--lat_deg", o.origin_lat_deg, "WGS84 latitude of the origin (deg)")->capture_default_str();
  cmd->add_option("--lon_deg", o.origin_lon_deg, "WGS84 longitude of the origin (deg)")->capture_default_str();
  cmd->add_option("--alt_m", o.origin_alt_m, "WGS84 ellipsoidal height of the origin (m)")->capture_default_str();
  cmd->add_flag("--no_progress", cli->quiet_progress, "do not print progress");
  // Spellings before units were part of every length/time/rate flag (hidden, deprecated).
  AddDeprecatedAlias(*cmd, "--camera_rate", "--camera_rate_hz", o.camera_rate_hz);
  AddDeprecatedAlias(*cmd, "--imu_rate", "--imu_rate_hz", o.imu.rate_hz);
  AddDeprecatedAlias(*cmd, "--depth_max_range", "--depth_max_range_m", o.depth_noise.max_range_m);
  AddDeprecatedAlias(*cmd, "--exposure", "--exposure_s", o.exposure_s);
  AddDeprecatedAlias(*cmd, "--depth_units", "--depth_units_per_metre", o.depth_units_per_metre);
  AddDeprecatedAlias(*cmd, "--altitude", "--altitude_m", o.altitude_m);
  AddDeprecatedAlias(*cmd, "--lat", "--lat_deg", o.origin_lat_deg);
  AddDeprecatedAlias(*cmd, "--lon", "--lon_deg", o.origin_lon_deg);
  AddDeprecatedAlias(*cmd, "--alt", "--alt_m", o.origin_alt_m);
  // Not a CLI11 callback: those run inside the parse, before the logging flags are applied.
  *run = [cli, &tool]() {
    cli->context.quiet = tool.quiet();
    return Run(*cli);
  };
  return Status::Ok();
}

}  // namespace semslam::tools
