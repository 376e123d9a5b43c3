// to/from JSON of libs/mvs's options (mvs_depth) and its summary.
#include "options_json.h"

namespace semslam::mvs {

SEMSLAM_JSON_DEFINE_FIELDS(ViewSelectionOptions, target_baseline_ratio, min_baseline_ratio, max_baseline_ratio,
                           target_angle_deg, min_angle_deg, max_angle_deg, min_overlap, max_views)
SEMSLAM_JSON_DEFINE_FIELDS(PatchMatchOptions, window_radius, window_step, sigma_spatial_px, sigma_color, iterations,
                           top_k, sweep_planes, max_normal_angle_deg, pyramid_levels, min_level_width_px, fine_iterations,
                           fine_first_scale, fine_near_propagation_only, geom_weight, geom_max_error,
                           geom_depth_tolerance, geom_iterations, num_threads, seed)
SEMSLAM_JSON_DEFINE_FIELDS(ConsistencyOptions, max_cost, max_reprojection_px, max_relative_depth_diff,
                           min_consistent_views)
SEMSLAM_JSON_DEFINE_FIELDS(PlaneRansacOptions, inlier_threshold_m, iterations, quantile, seed)
SEMSLAM_JSON_DEFINE_FIELDS(SearchDomainOptions, margin_ratio, min_band_m)
SEMSLAM_JSON_DEFINE_FIELDS(FusionOptions, min_num_pixels, max_reprojection_px, max_relative_depth_error,
                           max_normal_angle_deg, max_traversal_depth, neighbour_keyframes)
SEMSLAM_JSON_DEFINE_FIELDS(GeoAlignOptions, inlier_threshold_m, ransac_iterations, max_rms_m, max_rms_ratio,
                           min_inlier_ratio, min_spread_ratio, seed)
// Skipped: progress (callback).
SEMSLAM_JSON_DEFINE_FIELDS(MvsDepthOptions, dataset, workspace, layout, skip_bad_frames, trajectory, max_time_diff_s,
                           out_dir, first_frame, stride, max_frames, min_depth_m, max_depth_m, dynamic_domain,
                           keyframe_baseline_ratio, neighbour_keyframes, geom_consistency, views, patch_match, filter,
                           plane, domain, fusion, fuse, colmap_layout, colmap_max_points, evaluate, geo, geo_origin,
                           geo_align)

// run.json "results" of mvs_depth. Elsewhere in run.json: layout, dataset_frames, frames_posed
// (inputs), timings and total_s (timings, with patch_match_ms_per_keyframe).
void to_json(nlohmann::json& j, const MvsDepthSummary& s) {
  nlohmann::json keys = nlohmann::json::array();
  for (const MvsKeyframeSummary& k : s.keyframes)
    keys.push_back({{"frame", k.frame},
                    {"index", k.index},
                    {"sources", k.sources},
                    {"source_baseline_ratios", k.source_baseline_ratios},
                    {"domain", k.domain},
                    {"scene_depth_m", k.scene_depth_m},
                    {"patch_match_ms", k.patch_match_ms},
                    {"geometric_ms", k.geometric_ms},
                    {"estimated_pixels", k.estimated_pixels},
                    {"consistent_pixels", k.consistent_pixels}});
  nlohmann::json metrics = nullptr;
  if (s.metrics.evaluated)
    metrics = {{"within_1pct", s.metrics.within_1pct}, {"outlier_rate", s.metrics.outlier_rate},
               {"rmse_m", s.metrics.rmse_m},           {"mean_abs_m", s.metrics.mean_abs_m},
               {"density", s.metrics.density},         {"abs_rel", s.metrics.abs_rel},
               {"delta_1_25", s.metrics.delta_1_25},   {"evaluated_pixels", s.metrics.evaluated_pixels}};
  nlohmann::json geo = nullptr;  // the fields of geo.json (mvs_depth.cc MvsWriteGeoJson)
  if (s.geo.georeferenced) {
    const Sim3d& t = s.geo.alignment.enu_from_world;
    geo = {{"datum", "WGS84"},
           {"origin",
            {{"lat_deg", s.geo.origin.lat_deg}, {"lon_deg", s.geo.origin.lon_deg}, {"alt_m", s.geo.origin.alt_m}}},
           {"origin_source", s.geo.origin_source},
           {"enu_from_input",
            {{"scale", t.scale},
             {"rotation_xyzw", {t.rotation.x(), t.rotation.y(), t.rotation.z(), t.rotation.w()}},
             {"translation", {t.translation.x(), t.translation.y(), t.translation.z()}}}},
           {"residual",
            {{"rms_m", s.geo.alignment.rms_m},
             {"max_m", s.geo.alignment.max_residual_m},
             {"fixes", s.geo.alignment.fixes},
             {"inliers", s.geo.alignment.inliers},
             {"outliers", s.geo.outlier_names}}},
           {"fixes_file", s.geo.fixes_file},
           {"fixes_read", s.geo.fixes_read}};
  }
  j = {{"keyframes", keys},
       {"geo", geo},
       {"sparse_points", s.sparse_points},
       {"fused_points", s.fused_points},
       {"depth_metrics", metrics},
       {"outputs", s.outputs},
       {"warnings", s.warnings}};
}

}  // namespace semslam::mvs
