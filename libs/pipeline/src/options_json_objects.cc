// to/from JSON of libs/objects' options (map_objects) and its summary.
#include "options_json_objects.h"

namespace semslam::objects {

SEMSLAM_JSON_DEFINE_FIELDS(ObservationOptions, voxel_size_m, outlier_neighbors, outlier_stddev, min_points, min_pixels)
SEMSLAM_JSON_DEFINE_FIELDS(BoxFitOptions, z_low_quantile, z_high_quantile)
SEMSLAM_JSON_DEFINE_FIELDS(ObjectMapOptions, match_radius_m, max_score_points, min_overlap_score, duplicate_overlap, box_inflation_m, covisibility_frames,
                           require_same_class, voxel_size_m, max_measurement_probability, existence_hit,
                           existence_miss, existence_clamp, removal_probability, box)
SEMSLAM_JSON_DEFINE_FIELDS(TrackerOptions, min_iou, max_center_distance_m, birth_hits, death_misses, accel_sigma,
                           size_sigma, yaw_sigma, measurement_center_sigma, measurement_size_sigma,
                           measurement_yaw_sigma)
SEMSLAM_JSON_DEFINE_FIELDS(SupportOptions, enabled, bin_m, min_observed_frames, max_gap_m)
SEMSLAM_JSON_DEFINE_FIELDS(CooccurrenceCrfOptions, neighbour_radius_m, pairwise_weight, iterations, smoothing)
// Skipped: progress (callback).
SEMSLAM_JSON_DEFINE_FIELDS(MapObjectsOptions, dataset, layout, trajectory, transform, max_pose_time_diff_s,
                           skip_unposed_frames, skip_bad_frames, segmentation_dir, out_dir, first_frame, stride,
                           max_frames, min_depth_m, max_depth_m, depth_units_per_metre, classes, excluded_classes,
                           observation, map, tracker, cooccurrence, crf, dynamic_displacement_m,
                           dynamic_vacated_share, dynamic_min_frames, support, support_classes, min_observations,
                           prefetch_frames, ascii_ply)

// run.json "results" of map_objects. Elsewhere in run.json: layout, dataset_frames (inputs),
// timings and total_s (timings).
void to_json(nlohmann::json& j, const MapObjectsSummary& s) {
  j = {{"frames_selected", s.frames_selected},
       {"frames_used", s.frames_used},
       {"frames_unposed", s.frames_unposed},
       {"frames_without_labels", s.frames_without_labels},
       {"observations", s.observations},
       {"objects", s.objects},
       {"objects_removed", s.objects_removed},
       {"tracks", s.tracks},
       {"dynamic_objects", s.dynamic_objects},
       {"crf_edges", s.crf_edges},
       {"crf_relabelled", s.crf_relabelled},
       {"classes", s.classes},
       {"outputs", s.outputs},
       {"warnings", s.warnings}};
}

}  // namespace semslam::objects
