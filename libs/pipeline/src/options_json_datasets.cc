// to/from JSON of libs/datasets' options (dataset info / convert) and their summaries.
#include "options_json.h"
#include "semslam/core/camera.h"
#include "semslam/core/check.h"
#include "semslam/core/trajectory.h"

namespace semslam::datasets {

SEMSLAM_JSON_DEFINE_FIELDS(SummaryOptions, depth_samples)
SEMSLAM_JSON_DEFINE_FIELDS(OpenOptions, layout, max_time_diff_s, time_offset_s, fail_on_error_diagnostics, max_gt_gap_s)
// Skipped: progress (callback).
SEMSLAM_JSON_DEFINE_FIELDS(ConvertOptions, input, output, to, open, overwrite)

namespace {

nlohmann::json DiagnosticsJson(const std::vector<Diagnostic>& diagnostics) {
  nlohmann::json d = nlohmann::json::array();
  for (const auto& x : diagnostics)
    d.push_back({{"severity", SeverityName(x.severity)}, {"code", x.code}, {"message", x.message}});
  return d;
}

}  // namespace

// The keys of datasets::SummaryToJson (what `dataset info --json` prints): layout, root, frames,
// first_stamp_s / last_stamp_s (decimal strings, 9 digits), duration_s, rate_hz, resolution,
// camera, depth, imu (+ imu_from_cam {translation, rotation_xyzw} when known), gravity_world
// (when known), ground_truth, diagnostics.
void to_json(nlohmann::json& j, const DatasetSummary& s) {
  j = nlohmann::json::object();
  j["layout"] = s.layout;
  j["root"] = s.root.string();
  j["frames"] = s.frames;
  j["first_stamp_s"] = FormatNsAsSeconds(s.first_stamp_ns, 9);
  j["last_stamp_s"] = FormatNsAsSeconds(s.last_stamp_ns, 9);
  j["duration_s"] = s.duration_s;
  j["rate_hz"] = s.rate_hz;
  j["resolution"] = {s.camera.width, s.camera.height};
  j["camera"] = {{"model", CameraModelName(s.camera.model)},
                 {"width", s.camera.width},
                 {"height", s.camera.height},
                 {"fx", s.camera.fx},
                 {"fy", s.camera.fy},
                 {"cx", s.camera.cx},
                 {"cy", s.camera.cy},
                 {"distortion", s.camera.distortion}};
  j["depth"] = {{"present", s.has_depth},
                {"registered_to_color", s.depth_registered_to_color},
                {"units_per_metre", s.depth_units_per_metre},
                {"frames_sampled", s.depth_frames_sampled},
                {"valid_fraction", s.depth_valid_fraction},
                {"min_m", s.depth_min_m},
                {"median_m", s.depth_median_m},
                {"max_m", s.depth_max_m}};
  j["imu"] = {{"samples", s.imu_samples}, {"rate_hz", s.imu_rate_hz}, {"has_gyro", s.imu_has_gyro}};
  if (s.imu_from_cam) {
    const Rigid3d& p = *s.imu_from_cam;
    j["imu"]["imu_from_cam"] = {
        {"translation", {p.translation.x(), p.translation.y(), p.translation.z()}},
        {"rotation_xyzw", {p.rotation.x(), p.rotation.y(), p.rotation.z(), p.rotation.w()}}};
  }
  if (s.gravity_world) j["gravity_world"] = *s.gravity_world;
  j["ground_truth"] = {{"poses", s.gt_poses}, {"frames_with_gt", s.frames_with_gt}, {"coverage", s.gt_coverage}};
  j["diagnostics"] = DiagnosticsJson(s.diagnostics);
}

// run.json "results" of `dataset convert`. Elsewhere in run.json: input_layout (inputs.layout);
// input_diagnostics are logged, not written.
void to_json(nlohmann::json& j, const ConvertSummary& s) {
  j = {{"frames", s.frames},
       {"gt_poses", s.gt_poses},
       {"imu_samples", s.imu_samples},
       {"depth_pixels_clipped", s.depth_pixels_clipped}};
}

}  // namespace semslam::datasets
