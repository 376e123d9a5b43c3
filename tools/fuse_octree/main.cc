// fuse_octree: fuses a dataset's depth frames (with optional semantic labels) into a semantic
// occupancy octree on liboctomap and writes map.ot, map_color.ot and occupied.ply.
// docs/tools/fuse_octree.md.
#include <string>
#include <vector>

#include "semslam/pipeline/fuse_octree_tool.h"
#include "semslam/tools/tool_common.h"

namespace {

int Main(int argc, char** argv) {
  using namespace semslam;
  using namespace semslam::mapping;
  tools::ToolMain tool("fuse_octree", argc, argv);
  FuseOctreeOptions o;
  if (Status s = tool.PreloadConfig(&o); !s.ok()) return tool.Fail(s);
  CLI::App app{"Fuse depth frames (and semantic labels) into a semantic occupancy octree (OctoMap) written into --out: "
               "map.ot, map_color.ot (octovis), occupied.ply, labels.csv, run.json."};
  tool.AddStandardFlags(app);
  std::string dataset = o.input.dataset.string(), trajectory = o.input.trajectory.string();
  std::string transform = o.input.transform.string(), labels = o.input.labels_dir.string();
  std::string out = o.input.out_dir.string(), mode = OctreeInsertModeName(o.octree.mode);
  std::string label_source = LabelSourceName(o.input.label_source), color_by = o.semantic_colors ? "semantic" : "rgb";
  bool no_color = !o.input.use_color;
  app.add_option("--dataset", dataset, "dataset folder (any layout datasets::OpenDataset reads); required (flag or --config)");
  app.add_option("--layout", o.input.layout, "dataset layout, or auto")->capture_default_str();
  app.add_option("--trajectory", trajectory,
                 "world_from_cam trajectory (TUM or another io format) matched by stamp; default: the dataset's "
                 "ground truth");
  app.add_option("--transform", transform, "4x4 transform file applied to every --trajectory pose");
  app.add_option("--max_time_diff_s", o.input.max_pose_time_diff_s,
                 "largest gap between the bracketing poses (or to the nearest pose) a frame may take its pose from")
      ->capture_default_str();
  app.add_flag("--skip_unposed_frames", o.input.skip_unposed_frames,
               "skip frames the trajectory does not cover instead of failing");
  app.add_flag(
      "--skip_bad_frames", o.input.skip_bad_frames,
      "leave out frames whose colour or depth image is missing, corrupt or of the wrong type or size (a warning "
      "naming the file each; run.json results.skipped_frames lists them) instead of failing");
  app.add_option("--labels", labels,
                 "segment output folder: labels/<frame>.png, optional confidence/<frame>.png and labels.csv");
  app.add_option("--label_source", label_source, "with --labels: auto, argmax or topk (as fuse_tsdf)")
      ->capture_default_str();
  app.add_option("--skip_classes", o.input.skip_classes, "classes not fused (names or ids; with --labels)")
      ->capture_default_str();
  app.add_option("--frames_without_labels", o.input.frames_without_labels,
                 "with --labels, a frame without labels/<frame>.png: geometry, skip or error")
      ->capture_default_str();
  app.add_option("--out", out, "output folder (written atomically); required (flag or --config)");
  app.add_option("--resolution_m", o.octree.resolution_m, "leaf edge length in metres")->capture_default_str();
  app.add_option("--min_depth_m", o.octree.min_depth_m, "ignore depth below")->capture_default_str();
  app.add_option("--max_depth_m", o.octree.max_depth_m, "ignore depth above")->capture_default_str();
  app.add_option("--max_range_m", o.octree.max_range_m,
                 "points farther from the sensor clear their ray up to this range only (OctoMap's maxrange; <= 0: "
                 "no limit)")
      ->capture_default_str();
  app.add_option("--prob_hit", o.octree.prob_hit, "sensor model: occupancy probability of a hit")
      ->capture_default_str();
  app.add_option("--prob_miss", o.octree.prob_miss, "sensor model: occupancy probability of a miss")
      ->capture_default_str();
  app.add_option("--clamping_min", o.octree.clamping_min, "occupancy clamping, lower bound")->capture_default_str();
  app.add_option("--clamping_max", o.octree.clamping_max, "occupancy clamping, upper bound")->capture_default_str();
  app.add_option("--mode", mode,
                 "fast (one ray per endpoint voxel, parallel) or compatible (equals liboctomap's insertPointCloud)")
      ->capture_default_str();
  app.add_option("--depth_units_per_metre", o.input.depth_units_per_metre,
                 "override the dataset's raw depth units per metre (0: the dataset's)")
      ->capture_default_str();
  app.add_flag("--no_color", no_color, "do not read or fuse colour");
  app.add_option("--color_by", color_by, "map_color.ot colours: semantic (class colour where labelled) or rgb")
      ->capture_default_str();
  app.add_option("--first_frame", o.input.first_frame, "first frame index")->capture_default_str();
  app.add_option("--stride", o.input.stride, "use every n-th frame")->capture_default_str();
  app.add_option("--max_frames", o.input.max_frames, "at most this many frames (0: all)")->capture_default_str();
  app.add_option("--prefetch_frames", o.input.prefetch_frames, "frames decoded ahead in a separate thread (0: none)")
      ->capture_default_str();
  app.add_option("--threads", o.octree.num_threads, "worker threads (0: all cores)")->capture_default_str();
  app.add_flag("--ascii", o.ascii_ply, "ASCII PLY instead of binary");
  pipeline::OctreeQueryOptions query;
  std::string query_map, query_file, query_out;
  app.add_option("--map", query_map,
                 "query mode: a written map (map.ot or its folder); answers --query / --query_file, one JSON line "
                 "each (no --dataset / --out)");
  app.add_option("--query", query.queries,
                 "with --map: 'point X Y Z', 'ray OX OY OZ DX DY DZ [MAX_RANGE_M]' or 'box X0 Y0 Z0 X1 Y1 Z1' "
                 "(repeatable)");
  app.add_option("--query_file", query_file, "with --map: a file of queries, one per line ('#' comments)");
  app.add_option("--query_out", query_out, "with --map: also write the answers as one JSON array to this file");
  std::vector<double> slice_z;
  if (o.write_slice) slice_z = {o.slice_z_min_m, o.slice_z_max_m};
  app.add_option("--slice_z_m", slice_z,
                 "ZMIN ZMAX: also write slice.pgm + slice.yaml, the 2D occupancy grid of this height band (ROS "
                 "map_server)")
      ->expected(2);
  if (const int code = tool.Parse(app); code >= 0) return code;
  if (!query_map.empty()) {
    query.map = query_map;
    query.query_file = query_file;
    query.out_file = query_out;
    return tool.Exit(pipeline::RunOctreeQueries(query));
  }
  if (!query.queries.empty() || !query_file.empty() || !query_out.empty())
    return tool.Fail(InvalidArgument("--query, --query_file and --query_out need --map (a written map.ot)"));
  if (dataset.empty()) return tool.Fail(InvalidArgument("--dataset is required (as a flag or in --config)"));
  if (out.empty()) return tool.Fail(InvalidArgument("--out is required (as a flag or in --config)"));

  auto parsed_mode = ParseOctreeInsertMode(mode);
  if (!parsed_mode.ok()) return tool.Fail(parsed_mode.status().WithContext("--mode"));
  auto source = ParseLabelSource(label_source);
  if (!source.ok()) return tool.Fail(source.status().WithContext("--label_source"));
  if (color_by != "semantic" && color_by != "rgb")
    return tool.Fail(InvalidArgument("--color_by must be semantic or rgb, got '" + color_by + "'"));
  o.octree.mode = *parsed_mode;
  o.input.label_source = *source;
  o.input.dataset = dataset;
  o.input.trajectory = trajectory;
  o.input.transform = transform;
  o.input.labels_dir = labels;
  o.input.out_dir = out;
  o.input.use_color = !no_color;
  o.semantic_colors = color_by == "semantic";
  o.write_slice = slice_z.size() == 2;
  if (o.write_slice) {
    o.slice_z_min_m = slice_z[0];
    o.slice_z_max_m = slice_z[1];
  }
  return tool.Exit(pipeline::RunFuseOctreeTool(o, tool.context()));
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("fuse_octree", argc, argv, Main); }
