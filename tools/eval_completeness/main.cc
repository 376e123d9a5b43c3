// eval_completeness: geometric and semantic accuracy of a reconstruction against ground truth.
//   eval_completeness --rec rec.ply --gt gt_mesh.ply --out DIR
// writes DIR/metrics.json (accuracy.mean, completeness.median, ... in metres), DIR/metrics.md /
// .csv (tables), colourised PLYs and DIR/run.json. See docs/tools/eval_completeness.md.
#include <iostream>

#include "semslam/core/progress.h"
#include "semslam/core/timer.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/eval/reconstruction_eval.h"
#include "semslam/tools/tool_common.h"

namespace {

using semslam::Status;

struct ObservedFrames {
  std::string dataset;
  int pixel_stride = 4;
  int frame_step = 1;
  double max_depth_m = 0;
};

// Observed space from a dataset's depth frames and ground-truth poses (world = GT frame): the
// voxels of the back-projected depth, grown by `dilation`.
semslam::Expected<semslam::eval::VoxelMask> MaskFromFrames(const ObservedFrames& f, double voxel_size_m, int dilation) {
  SEMSLAM_ASSIGN_OR_RETURN(auto source, semslam::datasets::OpenDataset(f.dataset));
  if (!source->has_depth()) return semslam::FailedPrecondition(f.dataset + ": the dataset has no depth frames");
  const auto& gt = source->ground_truth();
  if (!gt || gt->empty())
    return semslam::FailedPrecondition(f.dataset + ": the dataset has no ground-truth poses to place its depth frames");
  if (f.pixel_stride < 1 || f.frame_step < 1)
    return semslam::InvalidArgument("--observed_pixel_stride and --observed_frame_step must be >= 1");
  semslam::eval::VoxelMask mask(voxel_size_m);
  semslam::datasets::ReadOptions read;
  read.color = false;
  read.imu = false;
  size_t used = 0;
  for (size_t i = 0; i < source->size(); i += static_cast<size_t>(f.frame_step)) {
    const auto world_from_cam = gt->PoseAt(source->stamp(i), semslam::PoseLookup::ExactOnly());
    if (!world_from_cam) continue;
    SEMSLAM_ASSIGN_OR_RETURN(const semslam::RgbdFrame frame, source->Read(i, read));
    mask.AddDepthImage(source->camera(), frame.depth, *world_from_cam, f.pixel_stride, dilation, f.max_depth_m);
    ++used;
  }
  if (used == 0)
    return semslam::FailedPrecondition(f.dataset + ": no depth frame has a ground-truth pose at its stamp");
  return mask;
}

int Main(int argc, char** argv) {
  const std::string kTool = "eval_completeness";
  semslam::eval::EvalCompletenessOptions o;
  auto& e = o.eval;
  std::string rec_path, gt_path, out_dir, transform, observed, rec_map, gt_map, label_set;
  std::string rec_mode = "auto", gt_mode = "auto", semantic = "auto";
  double icp_max_dist = 0;
  semslam::tools::CommonFlags common;

  CLI::App app{
      "Accuracy, completeness, F-scores (Tanks and Temples, ETH3D, DTU, ScanNet/Atlas) and semantic "
      "metrics of a reconstruction (mesh or cloud PLY) against a ground-truth mesh or cloud."};
  app.add_option("--rec", rec_path, "reconstruction PLY (mesh or point cloud, optional per-vertex 'label')")
      ->required();
  app.add_option("--gt", gt_path, "ground-truth PLY (mesh or point cloud, optional vertex or face 'label')")
      ->required();
  app.add_option("--out", out_dir, "output folder (metrics.json, tables, colourised PLYs, run.json)")->required();
  app.add_option("--rec_mode", rec_mode, "reconstruction as: auto (mesh when it has faces), mesh or cloud")
      ->capture_default_str();
  app.add_option("--gt_mode", gt_mode, "GT as: auto, mesh (point-to-triangle; needs faces) or cloud")
      ->capture_default_str();
  app.add_option("--density", e.sampling.density_per_m2, "mesh sampling density, points per m^2")
      ->capture_default_str();
  app.add_option("--seed", e.sampling.seed, "sampling seed")->capture_default_str();
  app.add_option("--voxel_size", e.voxel_size_m, "voxel downsampling of clouds in metres (0: off)")
      ->capture_default_str();
  app.add_option("--transform", transform, "4x4 gt_from_rec matrix file (rigid or Sim(3)), applied to the rec");
  app.add_option("--icp_max_dist", icp_max_dist,
                 "point-to-plane ICP refinement with this max correspondence distance in metres (0: no ICP)")
      ->capture_default_str();
  app.add_option("--icp_iterations", e.icp.max_iterations, "ICP iterations")->capture_default_str();
  app.add_option("--crop_margin", e.crop_margin_m, "crop both sides to the GT bounding box + margin (m; < 0: off)")
      ->capture_default_str();
  app.add_option("--observed_voxels", observed, "PLY whose points mark observed space; samples outside are dropped");
  ObservedFrames frames;
  app.add_option("--observed_dataset", frames.dataset,
                 "dataset folder whose depth frames, placed by its GT poses, mark observed space");
  app.add_option("--observed_pixel_stride", frames.pixel_stride, "pixel step of --observed_dataset depth")
      ->capture_default_str();
  app.add_option("--observed_frame_step", frames.frame_step, "frame step of --observed_dataset")->capture_default_str();
  app.add_option("--observed_max_depth", frames.max_depth_m, "ignore depths beyond this (m; 0: none)")
      ->capture_default_str();
  app.add_option("--observed_voxel_size", o.observed_voxel_size_m, "voxel size of the observed-space mask in metres")
      ->capture_default_str();
  app.add_option("--observed_dilation", o.observed_dilation, "voxels grown around each observed voxel")
      ->capture_default_str();
  app.add_option("--thresholds", e.thresholds_m, "fractions within these distances (m)")
      ->capture_default_str()
      ->delimiter(',');
  app.add_option("--tau", e.tnt_tau_m, "Tanks and Temples precision/recall/F threshold (m)")->capture_default_str();
  app.add_option("--eth3d_tolerances", e.eth3d_tolerances_m, "ETH3D tolerances (m)")
      ->capture_default_str()
      ->delimiter(',');
  app.add_option("--dtu_max_dist", e.dtu_max_dist_m, "DTU outlier cap for the mean distances (m)")
      ->capture_default_str();
  app.add_option("--atlas_voxel", e.atlas_voxel_m, "ScanNet/Atlas downsampling voxel (m)")->capture_default_str();
  app.add_option("--atlas_threshold", e.atlas_threshold_m, "ScanNet/Atlas precision/recall threshold (m)")
      ->capture_default_str();
  app.add_option("--semantic", semantic, "semantic metrics: auto (when both have labels), on (labels required), off")
      ->capture_default_str();
  app.add_option("--label_max_dist", e.label_max_dist_m, "label transfer distance rec -> GT samples (m)")
      ->capture_default_str();
  app.add_option("--ignore_label", e.ignore_label, "GT label skipped by semantic metrics (-1: none)")
      ->capture_default_str();
  app.add_flag("--unpredicted_as_errors", e.unpredicted_as_errors,
               "GT samples without a transferred label count as errors in IoU/accuracy");
  app.add_option("--rec_label_map", rec_map, "CSV src_id,dst_id mapping rec labels to the GT label set");
  app.add_option("--gt_label_map", gt_map, "CSV src_id,dst_id mapping GT labels");
  app.add_option("--labels", label_set, "label set CSV id,name,r,g,b for class names (default: indoor)");
  app.add_option("--table_formats", o.table_formats, "tables to write: md, csv, json, tex")
      ->capture_default_str()
      ->delimiter(',');
  bool no_colored = false;
  app.add_flag("--no_colored", no_colored, "do not write the colourised PLYs");
  app.add_option("--color_max_dist", o.color_max_dist_m, "distance at the red end of the colour ramp (m)")
      ->capture_default_str();
  semslam::tools::AddCommonFlags(app, &common);
  const int parsed = semslam::tools::ParseOrExit(app, argc, argv);
  if (parsed >= 0) return parsed;
  if (Status st = semslam::tools::ApplyCommonFlags(common); !st.ok()) return semslam::tools::ReportStatus(kTool, st);

  o.rec_path = rec_path;
  o.gt_path = gt_path;
  o.out_dir = out_dir;
  o.transform_path = transform;
  o.observed_voxels_path = observed;
  o.rec_label_map_path = rec_map;
  o.gt_label_map_path = gt_map;
  o.label_set_path = label_set;
  o.write_colored = !no_colored;
  auto rm = semslam::eval::ParseSurfaceMode(rec_mode);
  if (!rm.ok()) return semslam::tools::ReportStatus(kTool, rm.status());
  auto gm = semslam::eval::ParseSurfaceMode(gt_mode);
  if (!gm.ok()) return semslam::tools::ReportStatus(kTool, gm.status());
  auto sm = semslam::eval::ParseSemanticMode(semantic);
  if (!sm.ok()) return semslam::tools::ReportStatus(kTool, sm.status());
  e.rec_mode = *rm;
  e.gt_mode = *gm;
  e.semantic = *sm;
  e.icp_enabled = icp_max_dist > 0;
  if (e.icp_enabled) e.icp.max_correspondence_distance_m = icp_max_dist;
  if (!common.quiet) e.progress = semslam::LogProgress(1.0);

  semslam::Stopwatch total;
  if (!frames.dataset.empty()) {
    if (!(o.observed_voxel_size_m > 0))
      return semslam::tools::ReportStatus(kTool, semslam::InvalidArgument("--observed_voxel_size must be > 0"));
    auto mask = MaskFromFrames(frames, o.observed_voxel_size_m, o.observed_dilation);
    if (!mask.ok()) return semslam::tools::ReportStatus(kTool, mask.status());
    o.eval.observed_mask = std::move(*mask);
  }
  auto summary = semslam::eval::RunEvalCompleteness(o);
  if (!summary.ok()) return semslam::tools::ReportStatus(kTool, summary.status());

  const auto& r = summary->result;
  if (!common.quiet) {
    std::cout << "accuracy     mean " << r.accuracy.mean << " m  median " << r.accuracy.median << " m  ("
              << r.rec_samples << " rec samples)\n"
              << "completeness mean " << r.completeness.mean << " m  median " << r.completeness.median << " m  ("
              << r.gt_samples << " GT samples)\n"
              << "F-score@" << r.tanks_and_temples.threshold_m << " m " << r.tanks_and_temples.fscore << "\n";
    if (r.semantic)
      std::cout << "mIoU " << r.semantic->metrics.miou << "  completeness of semantics "
                << r.semantic->completeness_of_semantics << "\n";
    std::cout << "wrote " << (o.out_dir / "metrics.json").string() << std::endl;
  }

  semslam::tools::RunInfo info;
  info.tool = kTool;
  info.command_line = semslam::tools::CommandLine(argc, argv);
  for (const auto* opt : app.get_options()) {
    if (opt->get_name() == "--help") continue;
    const auto res = opt->results();
    std::string name = opt->get_name();
    while (!name.empty() && name.front() == '-') name.erase(name.begin());
    info.options[name] = res.empty() ? opt->get_default_str() : CLI::detail::join(res, ",");
  }
  info.inputs = {{"rec", rec_path}, {"gt", gt_path}};
  if (!transform.empty()) info.inputs["transform"] = transform;
  if (!frames.dataset.empty()) info.inputs["observed_dataset"] = frames.dataset;
  info.results = nlohmann::json::parse(summary->metrics_json);
  info.timings = {{"read_s", summary->read_seconds},
                  {"eval_s", summary->eval_seconds},
                  {"write_s", summary->write_seconds},
                  {"total_s", total.ElapsedSeconds()}};
  return semslam::tools::ReportStatus(kTool, semslam::tools::WriteRunJson(o.out_dir, info));
}

}  // namespace

int main(int argc, char** argv) { return Main(argc, argv); }
