// to/from JSON of libs/eval's options (eval_ate, eval_ate --compare, eval_completeness) and
// their summaries.
#include "options_json.h"

namespace semslam::eval {

void to_json(nlohmann::json& j, const SemanticMode& o) { j = SemanticModeName(o); }

void from_json(const nlohmann::json& j, SemanticMode& o) {
  if (!j.is_string()) throw pipeline::OptionsJsonError("expected a name (string)");
  o = pipeline::ValueOrThrow(ParseSemanticMode(j.get<std::string>()));
}

// ---------------------------------------------------------------------------------------------
// eval_ate

SEMSLAM_JSON_DEFINE_FIELDS(AssociationOptions, max_diff_s, offset_s, arithmetic, interpolate_gt,
                           max_interpolation_gap_s, t_start_s, t_end_s)
SEMSLAM_JSON_DEFINE_FIELDS(AlignmentOptions, method, n_to_align, align_t_start_s, align_t_end_s)
SEMSLAM_JSON_DEFINE_FIELDS(RpeOptions, delta, unit, all_pairs)
SEMSLAM_JSON_DEFINE_FIELDS(KittiOptions, lengths_m, step_frames)
SEMSLAM_JSON_DEFINE_FIELDS(RelativeErrorOptions, percentages, max_dist_diff_ratio)
SEMSLAM_JSON_DEFINE_FIELDS(TrajectoryEvaluationOptions, association, alignment, compute_rpe, rpe, compute_kitti, kitti,
                           compute_relative, relative, completion_max_gap_s)
SEMSLAM_JSON_DEFINE_FIELDS(RunsOptions, success_threshold_m, min_completion, completion_span)
// Skipped: gt_loader (callback: eval_ate sets it for a dataset folder given as --gt).
SEMSLAM_JSON_DEFINE_FIELDS(EvalAteOptions, gt_path, gt_format, gt_times, est_paths, est_names, est_format, est_times,
                           duplicate_stamps, run_paths, runs, sequence, gt_frame, evaluation, out_dir, table_formats,
                           write_aligned, write_plots, plot_plane)
SEMSLAM_JSON_DEFINE_FIELDS(CompareOptions, result_paths, out_dir, table_formats, baseline, max_regression_pct)

// run.json "results" of eval_ate: one object per estimate, keyed by its name, with ate_rmse_m,
// pairs and scale (without --gt: each trajectory's poses, duration_s and path_length_m). The full
// report is results.json (results_json); runs, gt_poses and written are not in run.json.
void to_json(nlohmann::json& j, const EvalAteSummary& s) {
  j = nlohmann::json::object();
  for (const TrajectoryEvaluation& e : s.estimates)
    j[e.name] = {{"ate_rmse_m", e.ate.translation_m.rmse}, {"pairs", e.matches.size()}, {"scale", e.alignment.scale()}};
  // Without --gt: the trajectories' figures (trajectories.json has them all).
  for (const TrajectoryInfo& t : s.trajectories)
    j[t.name] = {{"poses", t.poses}, {"duration_s", t.duration_s}, {"path_length_m", t.path_length_m}};
}


// ---------------------------------------------------------------------------------------------
// eval_completeness

SEMSLAM_JSON_DEFINE_FIELDS(SurfaceSamplingOptions, density_per_m2, seed, max_samples)
SEMSLAM_JSON_DEFINE_FIELDS(IcpOptions, max_correspondence_distance_m, max_iterations, convergence_translation_m,
                           convergence_rotation_rad, max_source_points)
// {"table": [[src_id, dst_id], ...]} in ascending src_id.
SEMSLAM_JSON_DEFINE_FIELDS(LabelMapping, table)

namespace {

// A 4x4 matrix as 4 rows of 4 numbers.
nlohmann::json MatrixJson(const Eigen::Matrix4d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

Eigen::Matrix4d MatrixFromJson(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 4) throw pipeline::OptionsJsonError("expected a 4x4 matrix (4 rows of 4 numbers)");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) m.row(r) = j[static_cast<size_t>(r)].get<Eigen::Vector4d>().transpose();
  return m;
}

}  // namespace

// Skipped: observed_mask (a voxel set built at run time from observed_voxels_path or the
// observed frames, not an option value) and progress (callback).
void to_json(nlohmann::json& j, const ReconstructionEvalOptions& o) {
  j = {{"rec_mode", o.rec_mode},
       {"gt_mode", o.gt_mode},
       {"sampling", o.sampling},
       {"voxel_size_m", o.voxel_size_m},
       {"gt_from_rec", MatrixJson(o.gt_from_rec)},
       {"icp_enabled", o.icp_enabled},
       {"icp", o.icp},
       {"crop_margin_m", o.crop_margin_m},
       {"thresholds_m", o.thresholds_m},
       {"tnt_tau_m", o.tnt_tau_m},
       {"eth3d_tolerances_m", o.eth3d_tolerances_m},
       {"dtu_max_dist_m", o.dtu_max_dist_m},
       {"atlas_voxel_m", o.atlas_voxel_m},
       {"atlas_threshold_m", o.atlas_threshold_m},
       {"semantic", o.semantic},
       {"label_max_dist_m", o.label_max_dist_m},
       {"ignore_label", o.ignore_label},
       {"unpredicted_as_errors", o.unpredicted_as_errors},
       {"rec_label_map", o.rec_label_map},
       {"gt_label_map", o.gt_label_map}};
}

void from_json(const nlohmann::json& j, ReconstructionEvalOptions& o) {
  j.at("rec_mode").get_to(o.rec_mode);
  j.at("gt_mode").get_to(o.gt_mode);
  j.at("sampling").get_to(o.sampling);
  j.at("voxel_size_m").get_to(o.voxel_size_m);
  o.gt_from_rec = MatrixFromJson(j.at("gt_from_rec"));
  j.at("icp_enabled").get_to(o.icp_enabled);
  j.at("icp").get_to(o.icp);
  j.at("crop_margin_m").get_to(o.crop_margin_m);
  j.at("thresholds_m").get_to(o.thresholds_m);
  j.at("tnt_tau_m").get_to(o.tnt_tau_m);
  j.at("eth3d_tolerances_m").get_to(o.eth3d_tolerances_m);
  j.at("dtu_max_dist_m").get_to(o.dtu_max_dist_m);
  j.at("atlas_voxel_m").get_to(o.atlas_voxel_m);
  j.at("atlas_threshold_m").get_to(o.atlas_threshold_m);
  j.at("semantic").get_to(o.semantic);
  j.at("label_max_dist_m").get_to(o.label_max_dist_m);
  j.at("ignore_label").get_to(o.ignore_label);
  j.at("unpredicted_as_errors").get_to(o.unpredicted_as_errors);
  j.at("rec_label_map").get_to(o.rec_label_map);
  j.at("gt_label_map").get_to(o.gt_label_map);
}

SEMSLAM_JSON_DEFINE_FIELDS(EvalCompletenessOptions, rec_path, gt_path, out_dir, transform_path, observed_voxels_path,
                           observed_voxel_size_m, observed_dilation, rec_label_map_path, gt_label_map_path,
                           label_set_path, table_formats, write_colored, color_max_dist_m, write_viewer, eval,
                           skip_classes)

// run.json "results" of eval_completeness: the metrics.json object (metrics_json, written by
// eval::MetricsToJson with the run's label set), {} when empty. Elsewhere in run.json:
// read_seconds / eval_seconds / write_seconds (timings read_s / eval_s / write_s).
void to_json(nlohmann::json& j, const EvalCompletenessSummary& s) {
  j = s.metrics_json.empty() ? nlohmann::json::object() : nlohmann::json::parse(s.metrics_json);
}

}  // namespace semslam::eval

namespace semslam::io {
void to_json(nlohmann::json& j, const ComparisonSummary& s) { j = {{"rows", s.rows}}; }
}  // namespace semslam::io
