// to/from JSON of libs/mapping's options (fuse_tsdf) and its summary.
#include "options_json.h"

namespace semslam::mapping {

SEMSLAM_JSON_DEFINE_FIELDS(IntegratorOptions, type, truncation_m, truncation_voxels, min_depth_m, max_depth_m,
                           max_weight, weighting, weight_dropoff, space_carving, skip_classes, num_threads, use_simd,
                           start_voxel_subsampling, max_consecutive_ray_collisions)
SEMSLAM_JSON_DEFINE_FIELDS(SemanticOptions, num_classes, measurement_probability, max_measurement_probability,
                           min_log_prob, ignore_label_zero)
SEMSLAM_JSON_DEFINE_FIELDS(MesherOptions, min_weight, min_color_weight, min_label_observations, color_mode, label_set,
                           compute_normals, num_threads)
// Skipped: progress (callback).
SEMSLAM_JSON_DEFINE_FIELDS(FuseTsdfOptions, dataset, from_map, layout, trajectory, transform, max_pose_time_diff_s,
                           skip_unposed_frames, skip_bad_frames, labels_dir, label_source, skip_classes, out_dir,
                           voxel_size_m, integrator, semantic, mesher, depth_units_per_metre, use_color, first_frame,
                           stride, max_frames, keyframe_min_translation_m, keyframe_min_rotation_deg, prefetch_frames,
                           write_point_cloud, save_map, ascii_ply, frames_without_labels, simplify_to)

// run.json "results" of fuse_tsdf, map_bytes as map_mb (MiB). Elsewhere in run.json: layout,
// dataset_frames, depth_registered_to_color (inputs), truncation_m (options, resolved), timings
// (pipeline::StageTimingsToJson) and total_s (timings), peak_rss_bytes (the writer's peak_rss_mb).
void to_json(nlohmann::json& j, const FuseTsdfSummary& s) {
  j = {{"frames_selected", s.frames_selected},
       {"frames_fused", s.frames_fused},
       {"frames_unposed", s.frames_unposed},
       {"valid_pixels", s.valid_pixels},
       {"skipped_pixels", s.skipped_pixels},
       {"frames_without_labels", s.frames_without_labels},
       {"instances", s.instances},
       {"semantic", s.semantic},
       {"label_source", s.label_source},
       {"topk", s.topk},
       {"num_classes", s.num_classes},
       {"blocks", s.blocks},
       {"observed_voxels", s.observed_voxels},
       {"map_mb", static_cast<double>(s.map_bytes) / (1024.0 * 1024.0)},
       {"mesh_vertices", s.mesh_vertices},
       {"mesh_faces", s.mesh_faces},
       {"mesh_faces_extracted", s.mesh_faces_extracted},
       {"mesh_min", s.mesh_min},
       {"mesh_max", s.mesh_max},
       {"truncation_m", s.truncation_m},
       {"outputs", s.outputs},
       {"warnings", s.warnings}};
}

}  // namespace semslam::mapping
