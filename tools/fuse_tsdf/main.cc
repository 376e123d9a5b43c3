// fuse_tsdf: fuses a dataset's RGB-D frames (with optional semantic labels) into a voxel-hashed
// TSDF and writes the mesh. docs/tools/fuse_tsdf.md.
#include <string>

#include "semslam/core/logging.h"
#include "semslam/mapping/fuse_tsdf.h"
#include "semslam/tools/tool_common.h"

namespace {

nlohmann::json TimingJson(const std::vector<std::pair<std::string, semslam::TimingSummary>>& stats) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [stage, s] : stats) {
    j[stage] = {{"count", s.count},         {"total_ms", s.total_ms}, {"mean_ms", s.mean_ms},
                {"median_ms", s.median_ms}, {"p95_ms", s.p95_ms},     {"max_ms", s.max_ms}};
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace semslam;
  using namespace semslam::mapping;
  CLI::App app{"Fuse RGB-D frames (and semantic labels) into a TSDF and write its mesh (mesh.ply) into --out."};
  FuseTsdfOptions o;
  tools::CommonFlags common;
  std::string dataset, trajectory, labels, out, integrator = IntegratorTypeName(o.integrator.type);
  std::string weighting = WeightingModeName(o.integrator.weighting);
  std::string color_by = MeshColorModeName(o.mesher.color_mode);
  std::string label_source = LabelSourceName(o.label_source);
  bool no_color = false, no_dropoff = false;
  int threads = 0;
  app.add_option("--dataset", dataset, "dataset folder (any layout datasets::OpenDataset reads)")->required();
  app.add_option("--layout", o.layout, "dataset layout, or auto")->capture_default_str();
  app.add_option("--trajectory", trajectory,
                 "world_from_cam trajectory (TUM or another io format) matched by stamp; default: the dataset's "
                 "ground truth");
  app.add_option("--max_pose_time_diff_s", o.max_pose_time_diff_s,
                 "largest gap between the bracketing poses (or to the nearest pose) a frame may take its pose from")
      ->capture_default_str();
  app.add_flag("--skip_unposed_frames", o.skip_unposed_frames,
               "skip frames the trajectory does not cover instead of failing");
  app.add_option("--labels", labels,
                 "segment output folder: labels/<frame>.png, optional confidence/<frame>.png and labels.csv");
  app.add_option("--label_source", label_source,
                 "with --labels: auto (topk/ when present and in labels.csv's ids), argmax (labels/ + confidence/) "
                 "or topk (topk/<frame>.ids.png + .probs.png fused as distributions)")
      ->capture_default_str();
  app.add_option("--skip_classes", o.skip_classes, "classes not fused (names or ids; with --labels)")
      ->capture_default_str();
  app.add_option("--out", out, "output folder")->required();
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
  app.add_flag("--ascii", o.ascii_ply, "ASCII PLY instead of binary");
  tools::AddCommonFlags(app, &common);
  if (const int code = tools::ParseOrExit(app, argc, argv); code >= 0) return code;
  if (Status s = tools::ApplyCommonFlags(common); !s.ok()) return tools::ReportStatus("fuse_tsdf", s);

  auto type = ParseIntegratorType(integrator);
  if (!type.ok()) return tools::ReportStatus("fuse_tsdf", type.status());
  auto weight_mode = ParseWeightingMode(weighting);
  if (!weight_mode.ok()) return tools::ReportStatus("fuse_tsdf", weight_mode.status());
  auto color_mode = ParseMeshColorMode(color_by);
  if (!color_mode.ok()) return tools::ReportStatus("fuse_tsdf", color_mode.status());
  auto source = ParseLabelSource(label_source);
  if (!source.ok()) return tools::ReportStatus("fuse_tsdf", source.status());
  o.label_source = *source;
  o.dataset = dataset;
  o.trajectory = trajectory;
  o.labels_dir = labels;
  o.out_dir = out;
  o.integrator.type = *type;
  o.integrator.weighting = *weight_mode;
  o.integrator.weight_dropoff = !no_dropoff;
  o.integrator.num_threads = threads;
  o.mesher.num_threads = threads;
  o.mesher.color_mode = *color_mode;
  o.use_color = !no_color;
  if (common.quiet) o.progress = SilentProgress();

  auto summary = RunFuseTsdf(o);
  if (!summary.ok()) return tools::ReportStatus("fuse_tsdf", summary.status());
  const FuseTsdfSummary& s = *summary;

  tools::RunInfo info;
  info.tool = "fuse_tsdf";
  info.command_line = tools::CommandLine(argc, argv);
  info.options = {{"layout", o.layout},
                  {"voxel_size_m", o.voxel_size_m},
                  {"truncation_m", s.truncation_m},
                  {"integrator", integrator},
                  {"min_depth_m", o.integrator.min_depth_m},
                  {"max_depth_m", o.integrator.max_depth_m},
                  {"max_weight", o.integrator.max_weight},
                  {"weighting", weighting},
                  {"weight_dropoff", o.integrator.weight_dropoff},
                  {"space_carving", o.integrator.space_carving},
                  {"skip_classes", o.skip_classes},
                  {"label_source", label_source},
                  {"color_by", color_by},
                  {"min_weight", o.mesher.min_weight},
                  {"depth_units_per_metre", o.depth_units_per_metre},
                  {"first_frame", o.first_frame},
                  {"stride", o.stride},
                  {"max_frames", o.max_frames},
                  {"keyframe_min_translation_m", o.keyframe_min_translation_m},
                  {"keyframe_min_rotation_deg", o.keyframe_min_rotation_deg},
                  {"prefetch_frames", o.prefetch_frames},
                  {"threads", threads}};
  info.inputs = {{"dataset", dataset},
                 {"layout", s.layout},
                 {"trajectory", trajectory.empty() ? "ground truth" : trajectory},
                 {"labels", labels},
                 {"dataset_frames", s.dataset_frames},
                 {"depth_registered_to_color", s.depth_registered_to_color}};
  nlohmann::json outputs = nlohmann::json::array();
  for (const auto& p : s.outputs) outputs.push_back(p.string());
  info.results = {{"frames_selected", s.frames_selected},
                  {"frames_fused", s.frames_fused},
                  {"frames_unposed", s.frames_unposed},
                  {"valid_pixels", s.valid_pixels},
                  {"skipped_pixels", s.skipped_pixels},
                  {"semantic", s.semantic},
                  {"label_source", s.label_source},
                  {"topk", s.topk},
                  {"num_classes", s.num_classes},
                  {"blocks", s.blocks},
                  {"observed_voxels", s.observed_voxels},
                  {"map_mb", s.map_bytes / (1024.0 * 1024.0)},
                  {"mesh_vertices", s.mesh_vertices},
                  {"mesh_faces", s.mesh_faces},
                  {"mesh_min", {s.mesh_min.x(), s.mesh_min.y(), s.mesh_min.z()}},
                  {"mesh_max", {s.mesh_max.x(), s.mesh_max.y(), s.mesh_max.z()}},
                  {"outputs", outputs},
                  {"warnings", s.warnings}};
  info.timings = TimingJson(s.timings);
  info.timings["total_s"] = s.total_s;
  if (Status w = tools::WriteRunJson(out, info); !w.ok()) return tools::ReportStatus("fuse_tsdf", w);
  SEMSLAM_LOG_INFO("fuse_tsdf: {} frames fused, mesh {} vertices / {} faces, integration {:.2f} ms/frame -> {}",
                   s.frames_fused, s.mesh_vertices, s.mesh_faces, s.Timing("integrate").median_ms,
                   (std::filesystem::path(out) / "mesh.ply").string());
  return 0;
}
