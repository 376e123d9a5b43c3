// eval_completeness: geometric and semantic accuracy of a reconstruction against ground truth.
//   eval_completeness --rec rec.ply --gt gt_mesh.ply --out DIR
// writes DIR/metrics.json (accuracy.mean, completeness.median, ... in metres), DIR/metrics.md /
// .csv (tables), colourised PLYs and DIR/run.json. See docs/tools/eval_completeness.md.
//   eval_completeness --compare RUN_DIR... [--baseline compare_table.json --max_regression PCT] --out DIR
// merges earlier runs into one table and gates it (exit 4 naming method, sequence and metric).
#include "semslam/pipeline/eval_completeness_tool.h"
#include "semslam/tools/tool_common.h"

namespace {

using semslam::Status;

// Spellings before units were part of every length flag (hidden, deprecated).
void AddDeprecatedSpellings(CLI::App& app, semslam::eval::EvalCompletenessOptions* o, double* icp_max_dist,
                            semslam::pipeline::ObservedDatasetOptions* frames) {
  semslam::tools::AddDeprecatedAlias(app, "--density", "--density_per_m2", o->eval.sampling.density_per_m2);
  semslam::tools::AddDeprecatedAlias(app, "--voxel_size", "--voxel_size_m", o->eval.voxel_size_m);
  semslam::tools::AddDeprecatedAlias(app, "--icp_max_dist", "--icp_max_dist_m", *icp_max_dist);
  semslam::tools::AddDeprecatedAlias(app, "--crop_margin", "--crop_margin_m", o->eval.crop_margin_m);
  semslam::tools::AddDeprecatedAlias(app, "--observed_max_depth", "--observed_max_depth_m", frames->max_depth_m);
  semslam::tools::AddDeprecatedAlias(app, "--observed_voxel_size", "--observed_voxel_size_m", o->observed_voxel_size_m);
  semslam::tools::AddDeprecatedAlias(app, "--thresholds", "--thresholds_m", o->eval.thresholds_m)->delimiter(',');
  semslam::tools::AddDeprecatedAlias(app, "--tau", "--tau_m", o->eval.tnt_tau_m);
  semslam::tools::AddDeprecatedAlias(app, "--eth3d_tolerances", "--eth3d_tolerances_m", o->eval.eth3d_tolerances_m)->delimiter(',');
  semslam::tools::AddDeprecatedAlias(app, "--dtu_max_dist", "--dtu_max_dist_m", o->eval.dtu_max_dist_m);
  semslam::tools::AddDeprecatedAlias(app, "--atlas_voxel", "--atlas_voxel_m", o->eval.atlas_voxel_m);
  semslam::tools::AddDeprecatedAlias(app, "--atlas_threshold", "--atlas_threshold_m", o->eval.atlas_threshold_m);
  semslam::tools::AddDeprecatedAlias(app, "--label_max_dist", "--label_max_dist_m", o->eval.label_max_dist_m);
  semslam::tools::AddDeprecatedAlias(app, "--color_max_dist", "--color_max_dist_m", o->color_max_dist_m);
}

// The metric thresholds of every benchmark's convention and the semantic-metric flags.
void AddMetricFlags(CLI::App& app, semslam::eval::ReconstructionEvalOptions* e, std::string* semantic) {
  app.add_option("--thresholds_m", e->thresholds_m, "fractions within these distances (m)")
      ->capture_default_str()
      ->delimiter(',');
  app.add_option("--tau_m", e->tnt_tau_m, "Tanks and Temples precision/recall/F threshold (m)")->capture_default_str();
  app.add_option("--eth3d_tolerances_m", e->eth3d_tolerances_m, "ETH3D tolerances (m)")
      ->capture_default_str()
      ->delimiter(',');
  app.add_option("--dtu_max_dist_m", e->dtu_max_dist_m, "DTU outlier cap for the mean distances (m)")
      ->capture_default_str();
  app.add_option("--atlas_voxel_m", e->atlas_voxel_m, "ScanNet/Atlas downsampling voxel (m)")->capture_default_str();
  app.add_option("--atlas_threshold_m", e->atlas_threshold_m, "ScanNet/Atlas precision/recall threshold (m)")
      ->capture_default_str();
  app.add_option("--semantic", *semantic, "semantic metrics: auto (when both have labels), on (labels required), off")
      ->capture_default_str();
  app.add_option("--label_max_dist_m", e->label_max_dist_m, "label transfer distance rec -> GT samples (m)")
      ->capture_default_str();
  app.add_option("--ignore_label", e->ignore_label, "GT label skipped by semantic metrics (-1: none)")
      ->capture_default_str();
  app.add_flag("--unpredicted_as_errors", e->unpredicted_as_errors,
               "GT samples without a transferred label count as errors in IoU/accuracy");
}

int Main(int argc, char** argv) {
  semslam::tools::ToolMain tool("eval_completeness", argc, argv);
  semslam::eval::EvalCompletenessOptions o;
  if (Status s = tool.PreloadConfig(&o); !s.ok()) return tool.Fail(s);
  auto& e = o.eval;
  std::string rec_path = o.rec_path.string(), gt_path = o.gt_path.string(), out_dir = o.out_dir.string();
  std::string transform = o.transform_path.string(), observed = o.observed_voxels_path.string();
  std::string rec_map = o.rec_label_map_path.string(), gt_map = o.gt_label_map_path.string();
  std::string label_set = o.label_set_path.string();
  std::string rec_mode = semslam::eval::SurfaceModeName(e.rec_mode), gt_mode = semslam::eval::SurfaceModeName(e.gt_mode);
  std::string semantic = semslam::eval::SemanticModeName(e.semantic);
  double icp_max_dist = e.icp_enabled ? e.icp.max_correspondence_distance_m : 0.0;

  CLI::App app{
      "Accuracy, completeness, F-scores (Tanks and Temples, ETH3D, DTU, ScanNet/Atlas) and semantic "
      "metrics of a reconstruction (mesh or cloud PLY) against a ground-truth mesh or cloud."};
  tool.AddStandardFlags(app);
  app.add_option("--rec", rec_path,
                 "reconstruction PLY (mesh or point cloud, optional per-vertex 'label'); required unless --compare");
  app.add_option("--gt", gt_path,
                 "ground-truth PLY (mesh or point cloud, optional vertex or face 'label'); required unless --compare");
  app.add_option("--out", out_dir, "output folder (metrics.json, tables, colourised PLYs, run.json)")
      ->required(o.out_dir.empty());
  semslam::tools::CompareFlags compare;
  semslam::tools::AddCompareFlags(app, &compare,
                                  "merge the metrics_table.json of these eval_completeness --out folders (named "
                                  ".../METHOD/SEQUENCE/) into one table, then exit");
  app.add_option("--rec_mode", rec_mode, "reconstruction as: auto (mesh when it has faces), mesh or cloud")
      ->capture_default_str();
  app.add_option("--gt_mode", gt_mode, "GT as: auto, mesh (point-to-triangle; needs faces) or cloud")
      ->capture_default_str();
  app.add_option("--density_per_m2", e.sampling.density_per_m2, "mesh sampling density, points per m^2")
      ->capture_default_str();
  app.add_option("--seed", e.sampling.seed, "sampling seed")->capture_default_str();
  app.add_option("--voxel_size_m", e.voxel_size_m, "voxel downsampling of clouds in metres (0: off)")
      ->capture_default_str();
  app.add_option("--transform", transform, "4x4 gt_from_rec matrix file (rigid or Sim(3)), applied to the rec");
  app.add_option("--icp_max_dist_m", icp_max_dist,
                 "point-to-plane ICP refinement with this max correspondence distance in metres (0: no ICP)")
      ->capture_default_str();
  app.add_option("--icp_iterations", e.icp.max_iterations, "ICP iterations")->capture_default_str();
  app.add_option("--crop_margin_m", e.crop_margin_m, "crop both sides to the GT bounding box + margin (m; < 0: off)")
      ->capture_default_str();
  app.add_option("--observed_voxels", observed, "PLY whose points mark observed space; samples outside are dropped");
  semslam::pipeline::ObservedDatasetOptions frames;
  app.add_option("--observed_dataset", frames.dataset,
                 "dataset folder whose depth frames, placed by its GT poses, mark observed space");
  app.add_option("--observed_pixel_stride", frames.pixel_stride, "pixel step of --observed_dataset depth")
      ->capture_default_str();
  app.add_option("--observed_frame_step", frames.frame_step, "frame step of --observed_dataset")->capture_default_str();
  app.add_option("--observed_max_depth_m", frames.max_depth_m, "ignore depths beyond this (m; 0: none)")
      ->capture_default_str();
  app.add_option("--observed_voxel_size_m", o.observed_voxel_size_m, "voxel size of the observed-space mask in metres")
      ->capture_default_str();
  app.add_option("--observed_dilation", o.observed_dilation, "voxels grown around each observed voxel")
      ->capture_default_str();
  AddMetricFlags(app, &e, &semantic);
  app.add_option("--rec_label_map", rec_map,
                 "label map YAML by class name (configs/label_maps/*.yaml; rec classes named by the labels.csv "
                 "beside --rec) into the --labels set; a CSV src_id,dst_id is deprecated");
  app.add_option("--gt_label_map", gt_map,
                 "label map YAML mapping GT classes (named by the labels.csv beside --gt) into the --labels set");
  app.add_option("--labels", label_set, "label set CSV id,name,r,g,b for class names (default: indoor)");
  app.add_option("--skip_classes", o.skip_classes,
                 "GT classes removed before scoring, as fuse_tsdf skips them (names or ids of --labels; '' none)")
      ->capture_default_str();
  app.add_option("--table_formats", o.table_formats, "tables to write: md, csv, json, tex")
      ->capture_default_str()
      ->delimiter(',');
  bool no_colored = false;
  app.add_flag("--no_colored", no_colored, "do not write the colourised PLYs");
  app.add_flag("--viewer", o.write_viewer,
               "also write viewer/index.html: view_scene's offline page of --rec coloured by its error (no server)");
  app.add_option("--color_max_dist_m", o.color_max_dist_m, "distance at the red end of the colour ramp (m)")
      ->capture_default_str();
  AddDeprecatedSpellings(app, &o, &icp_max_dist, &frames);
  if (const int code = tool.Parse(app); code >= 0) return code;
  if (Status s = compare.Check(); !s.ok()) return tool.Fail(s);
  if (!compare.compare.empty())
    return semslam::tools::RunCompareRunsMode(tool, semslam::pipeline::EvalCompletenessRunTable(), compare, out_dir,
                                              o.table_formats);
  if (rec_path.empty() || gt_path.empty())
    return tool.Fail(semslam::InvalidArgument(std::string(rec_path.empty() ? "--rec" : "--gt") +
                                              " is required (or --compare RUN_DIR... to merge earlier results)"));

  o.rec_path = rec_path;
  o.gt_path = gt_path;
  o.out_dir = out_dir;
  o.transform_path = transform;
  o.observed_voxels_path = observed;
  o.rec_label_map_path = rec_map;
  o.gt_label_map_path = gt_map;
  o.label_set_path = label_set;
  if (no_colored) o.write_colored = false;
  auto rm = semslam::eval::ParseSurfaceMode(rec_mode);
  if (!rm.ok()) return tool.Fail(rm.status());
  auto gm = semslam::eval::ParseSurfaceMode(gt_mode);
  if (!gm.ok()) return tool.Fail(gm.status());
  auto sm = semslam::eval::ParseSemanticMode(semantic);
  if (!sm.ok()) return tool.Fail(sm.status());
  e.rec_mode = *rm;
  e.gt_mode = *gm;
  e.semantic = *sm;
  e.icp_enabled = icp_max_dist > 0;
  if (e.icp_enabled) e.icp.max_correspondence_distance_m = icp_max_dist;
  return tool.Exit(semslam::pipeline::RunEvalCompletenessTool(o, frames, tool.context()));
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("eval_completeness", argc, argv, Main); }
