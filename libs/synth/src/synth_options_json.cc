#include "semslam/synth/synth_options_json.h"

#include <stdexcept>

#include <nlohmann/json.hpp>

namespace semslam::synth {

// The nested options (ADL finds them from the SynthOptions definitions below).
void to_json(nlohmann::json& j, const ImuSynthOptions& o) {
  j = {{"rate_hz", o.rate_hz},
       {"noise", o.noise},
       {"gyro_noise_density", o.densities.gyro_noise_density},
       {"gyro_random_walk", o.densities.gyro_random_walk},
       {"accel_noise_density", o.densities.accel_noise_density},
       {"accel_random_walk", o.densities.accel_random_walk},
       {"initial_gyro_bias_sigma", o.initial_gyro_bias_sigma},
       {"initial_accel_bias_sigma", o.initial_accel_bias_sigma},
       {"gravity_m_s2", o.gravity_m_s2}};
}

void from_json(const nlohmann::json& j, ImuSynthOptions& o) {
  j.at("rate_hz").get_to(o.rate_hz);
  j.at("noise").get_to(o.noise);
  j.at("gyro_noise_density").get_to(o.densities.gyro_noise_density);
  j.at("gyro_random_walk").get_to(o.densities.gyro_random_walk);
  j.at("accel_noise_density").get_to(o.densities.accel_noise_density);
  j.at("accel_random_walk").get_to(o.densities.accel_random_walk);
  j.at("initial_gyro_bias_sigma").get_to(o.initial_gyro_bias_sigma);
  j.at("initial_accel_bias_sigma").get_to(o.initial_accel_bias_sigma);
  j.at("gravity_m_s2").get_to(o.gravity_m_s2);
}

void to_json(nlohmann::json& j, const DepthNoiseOptions& o) {
  j = {{"enabled", o.enabled},
       {"axial_a_m", o.axial_a_m},
       {"axial_b_per_m", o.axial_b_per_m},
       {"axial_z0_m", o.axial_z0_m},
       {"axial_angle_c", o.axial_angle_c},
       {"lateral_sigma_px", o.lateral_sigma_px},
       {"baseline_m", o.baseline_m},
       {"disparity_subpixel", o.disparity_subpixel},
       {"max_incidence_deg", o.max_incidence_deg},
       {"edge_jump_m", o.edge_jump_m},
       {"edge_dropout_prob", o.edge_dropout_prob},
       {"random_dropout_prob", o.random_dropout_prob},
       {"min_range_m", o.min_range_m},
       {"max_range_m", o.max_range_m}};
}

void from_json(const nlohmann::json& j, DepthNoiseOptions& o) {
  j.at("enabled").get_to(o.enabled);
  j.at("axial_a_m").get_to(o.axial_a_m);
  j.at("axial_b_per_m").get_to(o.axial_b_per_m);
  j.at("axial_z0_m").get_to(o.axial_z0_m);
  j.at("axial_angle_c").get_to(o.axial_angle_c);
  j.at("lateral_sigma_px").get_to(o.lateral_sigma_px);
  j.at("baseline_m").get_to(o.baseline_m);
  j.at("disparity_subpixel").get_to(o.disparity_subpixel);
  j.at("max_incidence_deg").get_to(o.max_incidence_deg);
  j.at("edge_jump_m").get_to(o.edge_jump_m);
  j.at("edge_dropout_prob").get_to(o.edge_dropout_prob);
  j.at("random_dropout_prob").get_to(o.random_dropout_prob);
  j.at("min_range_m").get_to(o.min_range_m);
  j.at("max_range_m").get_to(o.max_range_m);
}

void to_json(nlohmann::json& j, const ColorNoiseOptions& o) {
  j = {{"enabled", o.enabled},
       {"sigma", o.sigma}};
}

void from_json(const nlohmann::json& j, ColorNoiseOptions& o) {
  j.at("enabled").get_to(o.enabled);
  j.at("sigma").get_to(o.sigma);
}

void to_json(nlohmann::json& j, const IndoorSceneOptions& o) {
  j = {{"min_room_size_m", o.min_room_size_m},
       {"max_room_size_m", o.max_room_size_m},
       {"min_height_m", o.min_height_m},
       {"max_height_m", o.max_height_m},
       {"furniture_ring_m", o.furniture_ring_m},
       {"windows", o.windows},
       {"extra_objects", o.extra_objects},
       {"texture_scale_m", o.texture_scale_m}};
}

void from_json(const nlohmann::json& j, IndoorSceneOptions& o) {
  j.at("min_room_size_m").get_to(o.min_room_size_m);
  j.at("max_room_size_m").get_to(o.max_room_size_m);
  j.at("min_height_m").get_to(o.min_height_m);
  j.at("max_height_m").get_to(o.max_height_m);
  j.at("furniture_ring_m").get_to(o.furniture_ring_m);
  j.at("windows").get_to(o.windows);
  j.at("extra_objects").get_to(o.extra_objects);
  j.at("texture_scale_m").get_to(o.texture_scale_m);
}

void to_json(nlohmann::json& j, const TerrainSceneOptions& o) {
  j = {{"size_m", o.size_m},
       {"cell_m", o.cell_m},
       {"hill_height_m", o.hill_height_m},
       {"buildings", o.buildings},
       {"trees", o.trees},
       {"texture_scale_m", o.texture_scale_m}};
}

void from_json(const nlohmann::json& j, TerrainSceneOptions& o) {
  j.at("size_m").get_to(o.size_m);
  j.at("cell_m").get_to(o.cell_m);
  j.at("hill_height_m").get_to(o.hill_height_m);
  j.at("buildings").get_to(o.buildings);
  j.at("trees").get_to(o.trees);
  j.at("texture_scale_m").get_to(o.texture_scale_m);
}

void to_json(nlohmann::json& j, const SynthOptions& o) {
  j = {{"out_dir", o.out_dir},
       {"scene", SceneKindName(o.scene)},
       {"trajectory", o.trajectory},
       {"frames", o.frames},
       {"seed", o.seed},
       {"width", o.width},
       {"height", o.height},
       {"fx", o.fx},
       {"fy", o.fy},
       {"cx", o.cx},
       {"cy", o.cy},
       {"distortion_model", o.distortion_model},
       {"distortion", o.distortion},
       {"camera_rate_hz", o.camera_rate_hz},
       {"depth_units_per_metre", o.depth_units_per_metre},
       {"speed_scale", o.speed_scale},
       {"altitude_m", o.altitude_m},
       {"oblique_deg", o.oblique_deg},
       {"imu", o.imu},
       {"depth_noise", o.depth_noise},
       {"color_noise", o.color_noise},
       {"motion_blur", {{"enabled", o.motion_blur}, {"exposure_s", o.exposure_s}, {"samples", o.blur_samples}}},
       {"dark", {{"start_s", o.dark_start_s}, {"duration_s", o.dark_duration_s}, {"brightness", o.dark_brightness}}},
       {"fast_rotation",
        {{"start_s", o.fast_rotation_start_s},
         {"duration_s", o.fast_rotation_duration_s},
         {"rate_rad_s", o.fast_rotation_rate_rad_s}}},
       {"dynamic_objects", o.dynamic_objects},
       {"indoor", o.indoor},
       {"terrain", o.terrain},
       {"geo_reference", o.geo_reference},
       {"origin", {{"lat_deg", o.origin_lat_deg}, {"lon_deg", o.origin_lon_deg}, {"alt_m", o.origin_alt_m}}}};
}

void from_json(const nlohmann::json& j, SynthOptions& o) {
  j.at("out_dir").get_to(o.out_dir);
  if (!j.at("scene").is_string()) throw std::invalid_argument("scene: expected a name (string)");
  const Expected<SceneKind> scene = ParseSceneKind(j.at("scene").get<std::string>());
  if (!scene.ok()) throw std::invalid_argument(scene.status().message());
  o.scene = *scene;
  j.at("trajectory").get_to(o.trajectory);
  j.at("frames").get_to(o.frames);
  j.at("seed").get_to(o.seed);
  j.at("width").get_to(o.width);
  j.at("height").get_to(o.height);
  j.at("fx").get_to(o.fx);
  j.at("fy").get_to(o.fy);
  j.at("cx").get_to(o.cx);
  j.at("cy").get_to(o.cy);
  j.at("distortion_model").get_to(o.distortion_model);
  j.at("distortion").get_to(o.distortion);
  j.at("camera_rate_hz").get_to(o.camera_rate_hz);
  j.at("depth_units_per_metre").get_to(o.depth_units_per_metre);
  j.at("speed_scale").get_to(o.speed_scale);
  j.at("altitude_m").get_to(o.altitude_m);
  j.at("oblique_deg").get_to(o.oblique_deg);
  j.at("imu").get_to(o.imu);
  j.at("depth_noise").get_to(o.depth_noise);
  j.at("color_noise").get_to(o.color_noise);
  const nlohmann::json& blur = j.at("motion_blur");
  blur.at("enabled").get_to(o.motion_blur);
  blur.at("exposure_s").get_to(o.exposure_s);
  blur.at("samples").get_to(o.blur_samples);
  if (j.contains("dark")) {  // optional: files written before the dark stretch existed lack it
    const nlohmann::json& dark = j.at("dark");
    dark.at("start_s").get_to(o.dark_start_s);
    dark.at("duration_s").get_to(o.dark_duration_s);
    dark.at("brightness").get_to(o.dark_brightness);
  }
  if (j.contains("fast_rotation")) {  // optional: files written before the fast rotation existed lack it
    const nlohmann::json& fast = j.at("fast_rotation");
    fast.at("start_s").get_to(o.fast_rotation_start_s);
    fast.at("duration_s").get_to(o.fast_rotation_duration_s);
    fast.at("rate_rad_s").get_to(o.fast_rotation_rate_rad_s);
  }
  j.at("dynamic_objects").get_to(o.dynamic_objects);
  j.at("indoor").get_to(o.indoor);
  j.at("terrain").get_to(o.terrain);
  j.at("geo_reference").get_to(o.geo_reference);
  const nlohmann::json& origin = j.at("origin");
  origin.at("lat_deg").get_to(o.origin_lat_deg);
  origin.at("lon_deg").get_to(o.origin_lon_deg);
  origin.at("alt_m").get_to(o.origin_alt_m);
}

}  // namespace semslam::synth
