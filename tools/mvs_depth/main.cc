// mvs_depth: depth and normal maps of a posed image sequence by CPU PatchMatch multi-view stereo
// (dynamic-baseline view selection, dynamic search domain, consistency filtering).
// docs/tools/mvs_depth.md.
//   mvs_depth --compare RUN_DIR... [--baseline compare_table.json --max_regression PCT] --out DIR
// merges the depth metrics of earlier runs into one table and gates it (exit 4 naming method,
// sequence and metric).
#include <string>

#include "semslam/pipeline/mvs_depth_tool.h"
#include "semslam/tools/tool_common.h"

namespace {

int Main(int argc, char** argv) {
  using namespace semslam;
  using namespace semslam::mvs;
  tools::ToolMain tool("mvs_depth", argc, argv);
  MvsDepthOptions o;
  if (Status s = tool.PreloadConfig(&o); !s.ok()) return tool.Fail(s);
  CLI::App app{"Estimate depth/<frame>.pfm and normal/<frame>.pfm for the keyframes of a posed image sequence (a "
               "semslam dataset or a COLMAP workspace) by PatchMatch multi-view stereo, fuse them into fused.ply and "
               "write COLMAP's dense layout (images/, sparse/, stereo/) and the maps as a posed RGB-D dataset "
               "(posed_rgbd/, for fuse_tsdf --dataset), into --out."};
  tool.AddStandardFlags(app);
  std::string dataset = o.dataset.string(), workspace = o.workspace.string(), trajectory = o.trajectory.string(),
              out = o.out_dir.string(), geo = o.geo.string();
  bool global_domain = false, no_eval = false, no_fuse = false, no_colmap = false;
  app.add_option("--dataset", dataset, "dataset folder (any layout datasets::OpenDataset reads)");
  app.add_option("--workspace", workspace,
                 "COLMAP workspace instead of --dataset: sparse/ (or sparse/0/) with cameras, images, points3D "
                 "(.txt or .bin; PINHOLE / SIMPLE_PINHOLE, or SIMPLE_RADIAL / RADIAL / OPENCV / FULL_OPENCV, "
                 "undistorted through the model as the images are read) and images/");
  app.add_option("--layout", o.layout, "dataset layout, or auto")->capture_default_str();
  app.add_flag("--skip_bad_frames", o.skip_bad_frames,
               "with --dataset: leave out frames whose colour or depth image is missing, corrupt or of the wrong type "
               "or size (a warning naming the file each; run.json results.skipped_frames lists them)");
  app.add_option("--trajectory", trajectory,
                 "world_from_cam trajectory (TUM or another io format) matched by stamp; default: the dataset's "
                 "ground truth");
  app.add_option("--max_time_diff_s", o.max_time_diff_s, "largest stamp gap a frame may take its pose across")
      ->capture_default_str();
  app.add_option("--geo", geo,
                 "GPS fix per image: CSV name,lat,lon,alt (WGS84 degrees, ellipsoidal metres; docs/formats.md; the "
                 "generator's geodetic.csv is one). The poses are mapped by the Sim(3) from their camera centres to "
                 "the fixes in local ENU before MVS: depth in metres, fused.ply in ENU, geo.json beside it");
  app.add_option("--geo_origin", o.geo_origin,
                 "with --geo: the WGS84 origin of the local ENU frame as lat,lon,alt (default: the file's first fix)");
  app.add_option("--out", out, "output folder")->required(o.out_dir.empty());
  app.add_option("--first_frame", o.first_frame, "first frame index")->capture_default_str();
  app.add_option("--stride", o.stride, "use every n-th frame")->capture_default_str();
  app.add_option("--max_frames", o.max_frames, "at most this many frames (0: all)")->capture_default_str();
  app.add_option("--min_depth_m", o.min_depth_m, "global search range: nearest depth")->capture_default_str();
  app.add_option("--max_depth_m", o.max_depth_m, "global search range: farthest depth")->capture_default_str();
  app.add_flag("--global_domain", global_domain,
               "search every pixel in [min_depth_m, max_depth_m] instead of the plane-bounded dynamic domain");
  app.add_option("--keyframe_baseline_ratio", o.keyframe_baseline_ratio,
                 "a new keyframe once the baseline to the last one reaches this fraction of the scene depth")
      ->capture_default_str();
  app.add_option("--max_views", o.views.max_views, "at most this many source views per keyframe")
      ->capture_default_str();
  app.add_option("--target_baseline_ratio", o.views.target_baseline_ratio,
                 "view selection: preferred baseline / scene depth")
      ->capture_default_str();
  app.add_option("--target_angle_deg", o.views.target_angle_deg, "view selection: preferred triangulation angle")
      ->capture_default_str();
  app.add_option("--iterations", o.patch_match.iterations, "PatchMatch iterations (red + black sweeps each)")
      ->capture_default_str();
  app.add_option("--window_radius", o.patch_match.window_radius, "matching window radius in pixels")
      ->capture_default_str();
  app.add_option("--sweep_planes", o.patch_match.sweep_planes,
                 "plane-sweep initialisation with this many fronto-parallel depths (0: random initialisation)")
      ->capture_default_str();
  app.add_option("--max_cost", o.filter.max_cost, "photometric cost limit (1 - NCC) of a kept pixel")
      ->capture_default_str();
  app.add_option("--min_consistent_views", o.filter.min_consistent_views,
                 "neighbouring keyframes that must agree with a pixel (forward-backward reprojection)")
      ->capture_default_str();
  app.add_option("--fusion_min_num_pixels", o.fusion.min_num_pixels,
                 "fusion: pixels (over all keyframes) a fused point needs")
      ->capture_default_str();
  app.add_option("--fusion_max_reprojection_px", o.fusion.max_reprojection_px,
                 "fusion: largest reprojection error of a pixel joining a point")
      ->capture_default_str();
  app.add_option("--fusion_max_depth_error", o.fusion.max_relative_depth_error,
                 "fusion: largest relative depth difference of a pixel joining a point")
      ->capture_default_str();
  app.add_option("--fusion_max_normal_deg", o.fusion.max_normal_angle_deg,
                 "fusion: largest normal angle of a pixel joining a point")
      ->capture_default_str();
  app.add_option("--fusion_neighbour_keyframes", o.fusion.neighbour_keyframes,
                 "fusion: keyframes either side a keyframe's points are projected into")
      ->capture_default_str();
  app.add_flag("--no_fuse", no_fuse, "do not write fused.ply");
  app.add_flag("--no_colmap_layout", no_colmap, "do not write COLMAP's dense layout (images/, sparse/, stereo/)");
  app.add_flag("--no_eval", no_eval, "do not score the depth maps against the dataset's depth");
  app.add_option("--threads", o.patch_match.num_threads, "worker threads (0: all cores)")->capture_default_str();
  tools::CompareFlags compare;
  tools::AddCompareFlags(app, &compare,
                         "merge the depth_metrics.json (row 'all') of these mvs_depth --out folders (named "
                         ".../METHOD/SEQUENCE/) into one table, then exit");
  if (const int code = tool.Parse(app); code >= 0) return code;
  if (Status s = compare.Check(); !s.ok()) return tool.Fail(s);
  if (!compare.compare.empty())
    return tools::RunCompareRunsMode(tool, pipeline::MvsDepthRunTable(), compare, out, {"md", "csv", "json", "tex"});

  o.dataset = dataset;
  o.workspace = workspace;
  o.trajectory = trajectory;
  o.out_dir = out;
  o.geo = geo;
  if (global_domain) o.dynamic_domain = false;
  if (no_eval) o.evaluate = false;
  if (no_fuse) o.fuse = false;
  if (no_colmap) o.colmap_layout = false;
  return tool.Exit(pipeline::RunMvsDepthTool(o, tool.context()));
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("mvs_depth", argc, argv, Main); }
