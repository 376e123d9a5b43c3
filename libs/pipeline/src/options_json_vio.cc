// to/from JSON of libs/vio's options (vio_run) and its summary.
#include "options_json.h"

#include <algorithm>
#include <cmath>

namespace semslam::vio {

SEMSLAM_JSON_DEFINE_FIELDS(FeatureTrackerOptions, detector, max_features, min_distance_px, fast_threshold,
                           fast_min_threshold, fast_surplus_factor, fast_max_threshold, detect_below_fraction,
                           shi_tomasi_quality, klt_window_px, klt_pyramid_levels, klt_max_iterations, klt_predict_flow,
                           klt_predicted_levels, fb_max_error_px, fb_pyramid_levels, border_px, rotation_prior,
                           rotation_prior_width_px)
SEMSLAM_JSON_DEFINE_FIELDS(FeatureDepthOptions, window_radius_px, min_depth_m, max_depth_m, min_valid_fraction,
                           edge_abs_m, edge_rel)
SEMSLAM_JSON_DEFINE_FIELDS(DepthNoiseModel, sigma0_m, k_per_m, z0_m)
SEMSLAM_JSON_DEFINE_FIELDS(PoseEstimatorOptions, reprojection_sigma_px, inlier_threshold_px, depth_inlier_sigmas,
                           ransac_max_iterations, ransac_confidence, min_inliers, refine_iterations, huber_sigmas,
                           use_depth, depth_noise)
SEMSLAM_JSON_DEFINE_FIELDS(SlidingWindowOptions, window_size, reprojection_sigma_px, huber_sigmas, use_depth_residuals,
                           depth_noise, max_iterations, marginalize, outlier_threshold_px)
SEMSLAM_JSON_DEFINE_FIELDS(KeyframeOptions, min_parallax_px, parallax_focal_px, min_tracked_landmarks,
                           max_interval_frames, min_parallax_interval_frames, compensate_rotation)
SEMSLAM_JSON_DEFINE_FIELDS(OrbExtractionOptions, max_features, pyramid_levels, scale_factor, fast_threshold)
SEMSLAM_JSON_DEFINE_FIELDS(PoseGraphOptions, segment_sigma_m, segment_sigma_rad, odometry_sigma_m, odometry_sigma_rad, loop_sigma_m, loop_sigma_rad,
                           loop_huber, max_iterations)
// keyframe_fallback.orb stays a library option (the config layout is two levels deep; the
// loop-closure extraction's defaults).
SEMSLAM_JSON_DEFINE_FIELDS(KeyframeFallbackOptions, enabled, keyframes, min_inliers, match_ratio)
SEMSLAM_JSON_DEFINE_FIELDS(OdometryOptions, tracker, depth, pose, window, keyframe, keyframe_fallback, min_init_features,
                           seed)

namespace {

// LoopDetectorOptions without its orb member (the config's "loop" section; orb is "loop_orb").
nlohmann::json LoopDetectorJson(const LoopDetectorOptions& o) {
  return {{"min_keyframe_gap", o.min_keyframe_gap},
          {"min_time_gap_s", o.min_time_gap_s},
          {"min_normalized_score", o.min_normalized_score},
          {"min_prior_score", o.min_prior_score},
          {"max_candidates", o.max_candidates},
          {"consistency_queries", o.consistency_queries},
          {"consistency_window", o.consistency_window},
          {"match_ratio", o.match_ratio},
          {"max_match_distance", o.max_match_distance},
          {"ransac_reprojection_px", o.ransac_reprojection_px},
          {"ransac_iterations", o.ransac_iterations},
          {"min_inliers", o.min_inliers},
          {"min_inlier_ratio", o.min_inlier_ratio},
          {"depth_agreement_m", o.depth_agreement_m},
          {"depth_agreement_rel", o.depth_agreement_rel},
          {"min_depth_agreement", o.min_depth_agreement}};
}

void LoopDetectorFromJson(const nlohmann::json& j, LoopDetectorOptions* o) {
  j.at("min_keyframe_gap").get_to(o->min_keyframe_gap);
  j.at("min_time_gap_s").get_to(o->min_time_gap_s);
  j.at("min_normalized_score").get_to(o->min_normalized_score);
  j.at("min_prior_score").get_to(o->min_prior_score);
  j.at("max_candidates").get_to(o->max_candidates);
  j.at("consistency_queries").get_to(o->consistency_queries);
  j.at("consistency_window").get_to(o->consistency_window);
  j.at("match_ratio").get_to(o->match_ratio);
  j.at("max_match_distance").get_to(o->max_match_distance);
  j.at("ransac_reprojection_px").get_to(o->ransac_reprojection_px);
  j.at("ransac_iterations").get_to(o->ransac_iterations);
  j.at("min_inliers").get_to(o->min_inliers);
  j.at("min_inlier_ratio").get_to(o->min_inlier_ratio);
  j.at("depth_agreement_m").get_to(o->depth_agreement_m);
  j.at("depth_agreement_rel").get_to(o->depth_agreement_rel);
  j.at("min_depth_agreement").get_to(o->min_depth_agreement);
}

// The odometry sections of the config layout, each OdometryOptions' member of the same name.
constexpr const char* kOdometrySections[] = {"tracker", "depth", "pose", "window", "keyframe", "keyframe_fallback"};

// color_from_depth as configs/vio/default.yaml writes it: {"translation": [x, y, z], "rotation_xyzw": [x, y, z, w]}.
nlohmann::json ColorFromDepthJson(const Rigid3d& p) {
  const Eigen::Quaterniond& q = p.rotation;
  return {{"translation", p.translation}, {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}

// A quaternion that is unit up to rounding is kept bit for bit (exact round trip); any other
// non-zero one is normalized (the rule of the former LoadVioConfig).
Rigid3d ColorFromDepthFromJson(const nlohmann::json& j) {
  Rigid3d p;
  p.translation = j.at("translation").get<Eigen::Vector3d>();
  const Eigen::Vector4d xyzw = j.at("rotation_xyzw").get<Eigen::Vector4d>();
  const double norm = xyzw.norm();
  if (!(norm > 0.0) || !std::isfinite(norm))
    throw pipeline::OptionsJsonError("color_from_depth.rotation_xyzw is not a rotation (norm " +
                                     std::to_string(norm) + ")");
  p.rotation = Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
  if (std::abs(norm - 1.0) > 1e-12) p.rotation.normalize();
  return p;
}

// pose / window sections carry no depth_noise of their own: the shared depth_noise section is
// applied to both.
nlohmann::json WithSharedDepthNoise(const nlohmann::json& j, const char* section) {
  nlohmann::json s = j.at(section);
  if (!s.is_object()) throw pipeline::OptionsJsonError(std::string(section) + ": expected a section (object)");
  if (s.contains("depth_noise"))
    throw pipeline::OptionsJsonError(std::string(section) +
                                     ".depth_noise: set the top-level depth_noise section (shared by pose and window)");
  s["depth_noise"] = j.at("depth_noise");
  return s;
}

}  // namespace

// The key layout of configs/vio/default.yaml (that of the former LoadVioConfig): top-level keys of
// VioRunOptions (color_from_depth as {translation, rotation_xyzw}, min_init_features of the
// odometry), the odometry's sections tracker / depth / pose / window / keyframe / keyframe_fallback, and depth_noise
// (window.depth_noise, applied to pose.depth_noise as well by from_json).
// Beyond that file: dataset, out_dir, labels_dir and
// odometry_seed (OdometryOptions::seed; vio_run sets it to seed). Not written: pose.depth_noise
// (= depth_noise; RunVio sets it from window.depth_noise), progress (callback).
void to_json(nlohmann::json& j, const VioRunOptions& o) {
  j = {{"dataset", o.dataset},
       {"out_dir", o.out_dir},
       {"layout", o.layout},
       {"seed", o.seed},
       {"first_frame", o.first_frame},
       {"stride", o.stride},
       {"max_frames", o.max_frames},
       {"skip_bad_frames", o.skip_bad_frames},
       {"labels_dir", o.labels_dir},
       {"dynamic_classes", o.dynamic_classes},
       {"unregistered_depth", o.unregistered_depth},
       {"depth_fx", o.depth_fx},
       {"depth_fy", o.depth_fy},
       {"depth_cx", o.depth_cx},
       {"depth_cy", o.depth_cy},
       {"unregistered_color_fx", o.unregistered_color_fx},
       {"unregistered_color_fy", o.unregistered_color_fy},
       {"unregistered_color_cx", o.unregistered_color_cx},
       {"unregistered_color_cy", o.unregistered_color_cy},
       {"color_from_depth", ColorFromDepthJson(o.color_from_depth)},
       {"pose_frame", o.pose_frame},
       {"depth_noise_source", o.depth_noise_source},
       {"noise_free_sigma0_m", o.noise_free_sigma0_m},
       {"noise_free_k_per_m", o.noise_free_k_per_m},
       {"imu", o.imu},
       {"loop_closure", o.loop_closure},
       {"vocabulary", o.vocabulary},
       {"loop", LoopDetectorJson(o.loop)},
       {"loop_orb", o.loop.orb},
       {"pose_graph", o.pose_graph}};
  const nlohmann::json odometry = o.odometry;
  for (const char* section : kOdometrySections) j[section] = odometry.at(section);
  j["pose"].erase("depth_noise");
  j["window"].erase("depth_noise");
  j["depth_noise"] = o.odometry.window.depth_noise;
  j["min_init_features"] = o.odometry.min_init_features;
  j["odometry_seed"] = o.odometry.seed;
}

void from_json(const nlohmann::json& j, VioRunOptions& o) {
  j.at("dataset").get_to(o.dataset);
  j.at("out_dir").get_to(o.out_dir);
  j.at("layout").get_to(o.layout);
  j.at("seed").get_to(o.seed);
  j.at("first_frame").get_to(o.first_frame);
  j.at("stride").get_to(o.stride);
  j.at("max_frames").get_to(o.max_frames);
  j.at("skip_bad_frames").get_to(o.skip_bad_frames);
  j.at("labels_dir").get_to(o.labels_dir);
  j.at("dynamic_classes").get_to(o.dynamic_classes);
  j.at("unregistered_depth").get_to(o.unregistered_depth);
  j.at("depth_fx").get_to(o.depth_fx);
  j.at("depth_fy").get_to(o.depth_fy);
  j.at("depth_cx").get_to(o.depth_cx);
  j.at("depth_cy").get_to(o.depth_cy);
  j.at("unregistered_color_fx").get_to(o.unregistered_color_fx);
  j.at("unregistered_color_fy").get_to(o.unregistered_color_fy);
  j.at("unregistered_color_cx").get_to(o.unregistered_color_cx);
  j.at("unregistered_color_cy").get_to(o.unregistered_color_cy);
  o.color_from_depth = ColorFromDepthFromJson(j.at("color_from_depth"));
  j.at("pose_frame").get_to(o.pose_frame);
  j.at("depth_noise_source").get_to(o.depth_noise_source);
  j.at("noise_free_sigma0_m").get_to(o.noise_free_sigma0_m);
  j.at("noise_free_k_per_m").get_to(o.noise_free_k_per_m);
  j.at("imu").get_to(o.imu);
  j.at("loop_closure").get_to(o.loop_closure);
  j.at("vocabulary").get_to(o.vocabulary);
  LoopDetectorFromJson(j.at("loop"), &o.loop);
  j.at("loop_orb").get_to(o.loop.orb);
  j.at("pose_graph").get_to(o.pose_graph);
  const nlohmann::json odometry = {{"tracker", j.at("tracker")},
                                   {"depth", j.at("depth")},
                                   {"pose", WithSharedDepthNoise(j, "pose")},
                                   {"window", WithSharedDepthNoise(j, "window")},
                                   {"keyframe", j.at("keyframe")},
                                   {"keyframe_fallback", j.at("keyframe_fallback")},
                                   {"min_init_features", j.at("min_init_features")},
                                   {"seed", j.at("odometry_seed")}};
  odometry.get_to(o.odometry);
}

namespace {

// VioSummary::ToJson's timing object: TimingSummary without min_ms.
nlohmann::json VioTimingJson(const TimingSummary& t) {
  nlohmann::json j = t;
  j.erase("min_ms");
  return j;
}

// run.json "results.imu_initialization": whether and when (frame index, seconds from the first
// frame) the visual-inertial initialization passed, its attempts, the last failure's reason, and
// the estimate (gravity, gyroscope bias, excitation) of the successful (or last) attempt.
nlohmann::json VioImuInitializationJson(const VioSummary& s) {
  const ImuInitializationInfo& i = s.imu_initialization;
  const ImuInitializationResult& r = i.result;
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  return {{"initialized", i.initialized},
          {"attempts", i.attempts},
          {"frame_index", i.frame_index},
          {"time_s", s.imu_initialization_time_s},
          {"last_failure", i.last_failure},
          {"gravity_world", vec(r.gravity_world)},
          {"gyro_bias", vec(r.gyro_bias)},
          {"rotation_deg", r.rotation_deg},
          {"accel_std_m_s2", r.accel_std_m_s2},
          {"unconstrained_gravity_m_s2", r.unconstrained_gravity_m_s2}};
}

// run.json "results.loop_closure": vocabulary, detector counts and times, pose graph.
nlohmann::json VioLoopClosureJson(const VioSummary& s) {
  const LoopQueryStats& l = s.loop_stats;
  const double keyframes = static_cast<double>(std::max<size_t>(1, l.queries + 1));
  return {{"enabled", s.loop_closure},
          {"vocabulary", s.vocabulary},
          {"vocabulary_words", s.vocabulary_words},
          {"vocabulary_load_ms", s.vocabulary_load_ms},
          {"queries", l.queries},
          {"candidates", l.candidates},
          {"verified", l.verified},
          {"accepted", l.accepted},
          {"rejected", l.rejected},
          {"features_ms_per_keyframe", s.loop_features_ms / keyframes},
          {"query_ms_per_keyframe", l.query_ms_total / keyframes},
          {"verify_ms_total", l.verify_ms_total},
          {"pose_graph_ms", s.pose_graph_ms},
          {"pose_graph_iterations", s.pose_graph_iterations},
          {"pose_graph_dof", s.pose_graph_4dof ? 4 : 6}};
}

}  // namespace

// The keys of VioSummary::ToJson (run.json "results" of vio_run); its timing objects
// frontend_ms / tracking_ms / backend_ms / total_ms have no min_ms. vio_run's run.json "timings"
// repeats their median_ms.
void to_json(nlohmann::json& j, const VioSummary& s) {
  nlohmann::json gaps = nlohmann::json::array();
  for (const auto& [first, last] : s.gaps) gaps.push_back({first, last});
  j = {{"frames", s.frames},
       {"keyframes", s.keyframes},
       {"tracked_frames", s.tracked_frames},
       {"lost_frames", s.lost_frames},
       {"reinitializations", s.reinitializations},
       {"relocalizations", s.relocalizations},
       {"gaps", gaps},
       {"depth_registered", s.depth_registered},
       {"depth_handling", s.depth_handling},
       {"pose_frame", s.pose_frame},
       {"depth_noise_model", s.depth_noise_model},
       {"layout", s.layout},
       {"frontend_ms", VioTimingJson(s.frontend)},
       {"tracking_ms", VioTimingJson(s.tracking)},
       {"backend_ms", VioTimingJson(s.backend)},
       {"total_ms", VioTimingJson(s.total)},
       {"mean_features", s.mean_features},
       {"mean_inliers", s.mean_inliers},
       {"frames_with_mask", s.frames_with_mask},
       {"inertial_frames", s.inertial_frames},
       {"recovered_frames", s.recovered_frames},
       {"imu_used", s.imu_used},
       {"imu_initialization", VioImuInitializationJson(s)},
       {"loop_closure", VioLoopClosureJson(s)}};
}

}  // namespace semslam::vio
