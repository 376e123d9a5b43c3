// fuse_tsdf: fuses a dataset's RGB-D frames (with optional semantic labels) into a voxel-hashed
// TSDF and writes the mesh. docs/tools/fuse_tsdf.md.
#include <string>

#include "semslam/pipeline/fuse_tsdf_tool.h"
#include "semslam/tools/tool_common.h"

namespace {

int Main(int argc, char** argv) {
  using namespace semslam;
  using namespace semslam::mapping;
  tools::ToolMain tool("fuse_tsdf", argc, argv);
  FuseTsdfOptions o;
  if (Status s = tool.PreloadConfig(&o); !s.ok()) return tool.Fail(s);
  CLI::App app{"Fuse RGB-D frames (and semantic labels) into a TSDF and write its mesh (mesh.ply) into --out."};
  tool.AddStandardFlags(app);
  std::string dataset = o.dataset.string(), trajectory = o.trajectory.string(), labels = o.labels_dir.string();
  std::string transform = o.transform.string(), from_map = o.from_map.string();
  std::string out = o.out_dir.string(), integrator = IntegratorTypeName(o.integrator.type);
  std::string weighting = WeightingModeName(o.integrator.weighting);
  std::string color_by = MeshColorModeName(o.mesher.color_mode);
  std::string label_source = LabelSourceName(o.label_source);
  bool no_color = false, no_dropoff = false;
  int threads = o.integrator.num_threads;
  app.add_option("--dataset", dataset, "dataset folder (any layout datasets::OpenDataset reads); required unless "
                 "--from_map");
  app.add_option("--from_map", from_map,
                 "re-mesh a saved map.tsdf (a --save_map run) with the mesher and output options given here, instead "
                 "of fusing: voxel size and truncation are the map's, labels.csv beside it names the classes");
  app.add_option("--layout", o.layout, "dataset layout, or auto")->capture_default_str();
  app.add_option("--trajectory", trajectory,
                 "world_from_cam trajectory (TUM or another io format) matched by stamp; default: the dataset's "
                 "ground truth");
  app.add_option("--transform", transform,
                 "4x4 transform file (rigid or Sim(3), e.g. eval_ate's alignment.txt) applied to every --trajectory "
                 "pose: fuse the estimate in the GT frame");
  app.add_option("--max_time_diff_s", o.max_pose_time_diff_s,
                 "largest gap between the bracketing poses (or to the nearest pose) a frame may take its pose from")
      ->capture_default_str();
  tools::AddDeprecatedAlias(app, "--max_pose_time_diff_s", "--max_time_diff_s", o.max_pose_time_diff_s);
  app.add_flag("--skip_unposed_frames", o.skip_unposed_frames,
               "skip frames the trajectory does not cover instead of failing");
  app.add_flag(
      "--skip_bad_frames", o.skip_bad_frames,
      "leave out frames whose colour or depth image is missing, corrupt or of the wrong type or size (a warning "
      "naming the file each; run.json results.skipped_frames lists them) instead of failing");
  app.add_option("--labels", labels,
                 "segment output folder: labels/<frame>.png, optional confidence/<frame>.png and labels.csv");
  app.add_option("--label_source", label_source,
                 "with --labels: auto (topk/ when present and in labels.csv's ids), argmax (labels/ + confidence/) "
                 "or topk (topk/<frame>.ids.png + .probs.png fused as distributions)")
      ->capture_default_str();
  app.add_option("--skip_classes", o.skip_classes, "classes not fused (names or ids; with --labels)")
      ->capture_default_str();
  app.add_option("--frames_without_labels", o.frames_without_labels,
                 "with --labels, a frame without labels/<frame>.png: geometry (fused without labels), skip or error")
      ->capture_default_str();
  app.add_option("--out", out, "output folder")->required(o.out_dir.empty());
  app.add_option("--voxel_size_m", o.voxel_size_m, "voxel size in metres")->capture_default_str();
  app.add_option("--truncation_m", o.integrator.truncation_m,
                 "truncation distance in metres (0: --truncation_voxels voxels)")
      ->capture_default_str();
  app.add_option("--truncation_voxels", o.integrator.truncation_voxels, "truncation in voxels when --truncation_m is 0")
      ->capture_default_str();
  app.add_option("--integrator", integrator, "simple, merged, fast or projective")->capture_default_str();
  app.add_option("--min_depth_m", o.integrator.min_depth_m, "ignore depth below")->capture_default_str();
  app.add_option("--max_depth_m", o.integrator.max_depth_m, "ignore depth above")->capture_default_str();
  app.add_option("--max_weight", o.integrator.max_weight, "voxel weights saturate here")->capture_default_str();
  app.add_option("--weighting", weighting, "constant or inverse_square_depth")->capture_default_str();
  app.add_flag("--no_weight_dropoff", no_dropoff, "no linear weight drop-off behind the surface");
  app.add_flag("--space_carving", o.integrator.space_carving, "also update the free space in front of the band");
  app.add_option("--depth_units_per_metre", o.depth_units_per_metre,
                 "override the dataset's raw depth units per metre (0: the dataset's)")
      ->capture_default_str();
  app.add_flag("--no_color", no_color, "do not read or fuse colour");
  app.add_option("--color_by", color_by, "mesh colour: rgb, semantic or confidence")->capture_default_str();
  app.add_option("--min_weight", o.mesher.min_weight, "mesh only cubes whose voxels all have this weight")
      ->capture_default_str();
  app.add_option("--min_label_observations", o.mesher.min_label_observations,
                 "a voxel's label counts after this many label measurements")
      ->capture_default_str();
  app.add_option("--measurement_probability", o.semantic.measurement_probability,
                 "probability of a label without a confidence image")
      ->capture_default_str();
  app.add_option("--first_frame", o.first_frame, "first frame index")->capture_default_str();
  app.add_option("--stride", o.stride, "use every n-th frame")->capture_default_str();
  app.add_option("--max_frames", o.max_frames, "at most this many frames (0: all)")->capture_default_str();
  app.add_option("--keyframe_min_translation_m", o.keyframe_min_translation_m,
                 "fuse a frame only after this much motion since the last fused one (0: off)")
      ->capture_default_str();
  app.add_option("--keyframe_min_rotation_deg", o.keyframe_min_rotation_deg, "or after this much rotation (0: off)")
      ->capture_default_str();
  app.add_option("--prefetch_frames", o.prefetch_frames, "frames decoded ahead in a separate thread (0: none)")
      ->capture_default_str();
  app.add_option("--threads", threads, "worker threads (0: all cores)")->capture_default_str();
  app.add_flag("--point_cloud", o.write_point_cloud, "also write points.ply (mesh vertices with attributes)");
  app.add_flag("--save_map", o.save_map, "also write the raw map map.tsdf");
  app.add_option("--simplify_to", o.simplify_to,
                 "label-preserving decimation of mesh.ply to at most N faces (0: the full mesh; points.ply keeps "
                 "every vertex)")
      ->capture_default_str();
  app.add_flag("--ascii", o.ascii_ply, "ASCII PLY instead of binary");
  if (const int code = tool.Parse(app); code >= 0) return code;

  auto type = ParseIntegratorType(integrator);
  if (!type.ok()) return tool.Fail(type.status());
  auto weight_mode = ParseWeightingMode(weighting);
  if (!weight_mode.ok()) return tool.Fail(weight_mode.status());
  auto color_mode = ParseMeshColorMode(color_by);
  if (!color_mode.ok()) return tool.Fail(color_mode.status());
  auto source = ParseLabelSource(label_source);
  if (!source.ok()) return tool.Fail(source.status());
  o.label_source = *source;
  o.dataset = dataset;
  o.from_map = from_map;
  o.trajectory = trajectory;
  o.transform = transform;
  o.labels_dir = labels;
  o.out_dir = out;
  o.integrator.type = *type;
  o.integrator.weighting = *weight_mode;
  if (no_dropoff) o.integrator.weight_dropoff = false;
  o.integrator.num_threads = threads;
  o.mesher.num_threads = threads;
  o.mesher.color_mode = *color_mode;
  if (no_color) o.use_color = false;
  return tool.Exit(pipeline::RunFuseTsdfTool(o, tool.context()));
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("fuse_tsdf", argc, argv, Main); }
