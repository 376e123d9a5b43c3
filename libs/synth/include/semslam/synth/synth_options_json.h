// The one JSON layout of SynthOptions: semslam_synth.json's "options" (SynthOptionsJson) and, in
// libs/pipeline's options codec, run.json's "options" and `dataset synth --config`.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include "semslam/synth/synth.h"

namespace semslam::synth {

// Every member as a key named like it, except: the scene by name; imu's ImuNoise densities beside
// its other members (no "densities" level); motion_blur / exposure_s / blur_samples as
// "motion_blur": {enabled, exposure_s, samples}; dark_* as "dark": {start_s, duration_s,
// brightness}; fast_rotation_* as "fast_rotation": {start_s, duration_s, rate_rad_s};
// origin_lat_deg / lon / alt as "origin": {lat_deg, lon_deg, alt_m}. Skipped:
// progress (a callback).
void to_json(nlohmann::json& j, const SynthOptions& o);
// Needs every key to_json writes, except "dark" and "fast_rotation" (files written before those
// existed lack them). Throws nlohmann::json::exception for a missing key or a value of the wrong JSON type,
// std::invalid_argument for a scene that is not a known name (as libs/pipeline's
// OptionsJsonError, which derives from it).
void from_json(const nlohmann::json& j, SynthOptions& o);

}  // namespace semslam::synth
