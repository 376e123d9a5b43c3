// to/from JSON of libs/segmentation's options (segment) and its summary.
#include "options_json.h"

namespace semslam::segmentation {

SEMSLAM_JSON_DEFINE_FIELDS(BackendOptions, threads, fast_path)
SEMSLAM_JSON_DEFINE_FIELDS(StructureOptions, grid_step_px, normal_window_cells, max_depth_jump, max_curvature,
                           horizontal_tolerance_deg, vertical_tolerance_deg, plane_distance_m, on_plane_fraction,
                           min_plane_fraction, min_floor_fraction, max_beyond_fraction, beyond_margin_m, max_recess_m,
                           max_walls, ransac_iterations, seed, max_depth_m)
SEMSLAM_JSON_DEFINE_FIELDS(MergeOptions, min_object_confidence, structure_confidence)
SEMSLAM_JSON_DEFINE_FIELDS(InstanceMaskOptions, bin_m, core_fraction, cluster_drop, min_pixels)
SEMSLAM_JSON_DEFINE_FIELDS(TemporalOptions, max_depth_difference, decay)
SEMSLAM_JSON_DEFINE_FIELDS(ObjectCrfOptions, iterations, weight, alpha, epsilon)
// Skipped: progress (callback). models_root is written as given (empty = DefaultModelsRoot());
// segmentation::OptionsToJson wrote the resolved folder.
SEMSLAM_JSON_DEFINE_FIELDS(SegmentRunOptions, images_dir, dataset, dataset_layout, skip_bad_frames, model_config,
                           models_root, out, stride, keyframes, max_frames, indoor, gravity, topk, overlay, confidence,
                           instance_masks, temporal_refinement, object_crf, cooccurrence, backend, structure, merge,
                           instances, temporal, crf)

// The keys of segmentation::SummaryToJson (run.json "results" of segment): model, task, source,
// frames, detections (detection models only), gravity_source (when set), warnings. Elsewhere in
// run.json: stages + timings (pipeline::StageTimingsToJson(stages, timings): "timings").
void to_json(nlohmann::json& j, const SegmentRunSummary& s) {
  j = nlohmann::json::object();
  j["model"] = s.model_name;
  j["task"] = s.task;
  j["source"] = s.source;
  j["frames"] = s.frames;
  if (s.task == "detection") j["detections"] = s.detections;
  if (!s.gravity_source.empty()) j["gravity_source"] = s.gravity_source;
  j["warnings"] = s.warnings;
}

}  // namespace semslam::segmentation
