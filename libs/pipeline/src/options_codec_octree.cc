// fuse_octree's options as JSON (run.json "options", --config) and their codec: compiled into
// semslam::pipeline_octree, the one target that links OctoMap, so that no other tool pulls the
// octree's enum names. The layout is flat (the fuse_tsdf input fields fuse_octree uses, then the
// octree's), the keys fuse_octree's run.json has written since it exists; from_json needs every key.
#include "options_codec_impl.h"
#include "semslam/mapping/fuse_octree.h"
#include "semslam/pipeline/fuse_octree_tool.h"

namespace semslam::mapping {

SEMSLAM_JSON_ENUM(OctreeInsertMode, OctreeInsertModeName, ParseOctreeInsertMode)

void to_json(nlohmann::json& j, const FuseOctreeOptions& o) {
  const FuseTsdfOptions& in = o.input;
  const OctreeOptions& t = o.octree;
  j = {{"dataset", in.dataset},
       {"layout", in.layout},
       {"trajectory", in.trajectory},
       {"transform", in.transform},
       {"max_pose_time_diff_s", in.max_pose_time_diff_s},
       {"skip_unposed_frames", in.skip_unposed_frames},
       {"skip_bad_frames", in.skip_bad_frames},
       {"labels", in.labels_dir},
       {"label_source", in.label_source},
       {"skip_classes", in.skip_classes},
       {"frames_without_labels", in.frames_without_labels},
       {"first_frame", in.first_frame},
       {"stride", in.stride},
       {"max_frames", in.max_frames},
       {"prefetch_frames", in.prefetch_frames},
       {"depth_units_per_metre", in.depth_units_per_metre},
       {"use_color", in.use_color},
       {"out", in.out_dir},
       {"resolution_m", t.resolution_m},
       {"min_depth_m", t.min_depth_m},
       {"max_depth_m", t.max_depth_m},
       {"max_range_m", t.max_range_m},
       {"prob_hit", t.prob_hit},
       {"prob_miss", t.prob_miss},
       {"clamping_min", t.clamping_min},
       {"clamping_max", t.clamping_max},
       {"occupancy_threshold", t.occupancy_threshold},
       {"mode", t.mode},
       {"threads", t.num_threads},
       {"semantic_colors", o.semantic_colors},
       {"ascii_ply", o.ascii_ply},
       // [] = no slice, else [z_min_m, z_max_m]
       {"slice_z_m",
        o.write_slice ? nlohmann::json::array({o.slice_z_min_m, o.slice_z_max_m}) : nlohmann::json::array()}};
}

void from_json(const nlohmann::json& j, FuseOctreeOptions& o) {
  FuseTsdfOptions& in = o.input;
  OctreeOptions& t = o.octree;
  j.at("dataset").get_to(in.dataset);
  j.at("layout").get_to(in.layout);
  j.at("trajectory").get_to(in.trajectory);
  j.at("transform").get_to(in.transform);
  j.at("max_pose_time_diff_s").get_to(in.max_pose_time_diff_s);
  j.at("skip_unposed_frames").get_to(in.skip_unposed_frames);
  j.at("skip_bad_frames").get_to(in.skip_bad_frames);
  j.at("labels").get_to(in.labels_dir);
  j.at("label_source").get_to(in.label_source);
  j.at("skip_classes").get_to(in.skip_classes);
  j.at("frames_without_labels").get_to(in.frames_without_labels);
  j.at("first_frame").get_to(in.first_frame);
  j.at("stride").get_to(in.stride);
  j.at("max_frames").get_to(in.max_frames);
  j.at("prefetch_frames").get_to(in.prefetch_frames);
  j.at("depth_units_per_metre").get_to(in.depth_units_per_metre);
  j.at("use_color").get_to(in.use_color);
  j.at("out").get_to(in.out_dir);
  j.at("resolution_m").get_to(t.resolution_m);
  j.at("min_depth_m").get_to(t.min_depth_m);
  j.at("max_depth_m").get_to(t.max_depth_m);
  j.at("max_range_m").get_to(t.max_range_m);
  j.at("prob_hit").get_to(t.prob_hit);
  j.at("prob_miss").get_to(t.prob_miss);
  j.at("clamping_min").get_to(t.clamping_min);
  j.at("clamping_max").get_to(t.clamping_max);
  j.at("occupancy_threshold").get_to(t.occupancy_threshold);
  j.at("mode").get_to(t.mode);
  j.at("threads").get_to(t.num_threads);
  j.at("semantic_colors").get_to(o.semantic_colors);
  j.at("ascii_ply").get_to(o.ascii_ply);
  const nlohmann::json& slice = j.at("slice_z_m");
  if (!slice.is_array() || (slice.size() != 0 && slice.size() != 2))
    throw pipeline::OptionsJsonError("slice_z_m: expected [] (no slice) or [z_min_m, z_max_m]");
  o.write_slice = slice.size() == 2;
  if (o.write_slice) {
    slice[0].get_to(o.slice_z_min_m);
    slice[1].get_to(o.slice_z_max_m);
  }
}

}  // namespace semslam::mapping

namespace semslam::pipeline {

SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(mapping::FuseOctreeOptions)

}  // namespace semslam::pipeline
