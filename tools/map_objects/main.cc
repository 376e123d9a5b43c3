// map_objects: builds an object map (objects with classes, gravity-aligned 3D boxes and points)
// from a dataset's depth frames and a segmentation folder's instance masks, and tracks the boxes
// with a Kalman filter. docs/tools/map_objects.md.
#include <string>

#include "semslam/pipeline/map_objects_tool.h"
#include "semslam/pipeline/options_codec_objects.h"
#include "semslam/tools/tool_common.h"

namespace {

using semslam::objects::MapObjectsOptions;

// The algorithm's flags (observation filter, association, labels, tracker).
void AddMapObjectsAlgorithmFlags(CLI::App& app, MapObjectsOptions& o) {
  app.add_option("--classes", o.classes, "object classes (label-set names); default: every class but "
                 "--excluded_classes")->capture_default_str();
  app.add_option("--excluded_classes", o.excluded_classes, "classes that are never objects (structure)")
      ->capture_default_str();
  app.add_option("--voxel_size_m", o.observation.voxel_size_m, "VoxelGrid leaf of an observation's points (0: off)")
      ->capture_default_str();
  app.add_option("--outlier_neighbors", o.observation.outlier_neighbors,
                 "StatisticalOutlierRemoval mean-K (0: no outlier removal)")->capture_default_str();
  app.add_option("--outlier_stddev", o.observation.outlier_stddev, "StatisticalOutlierRemoval stddev multiplier")
      ->capture_default_str();
  app.add_option("--min_points", o.observation.min_points, "instances with fewer filtered points are dropped")
      ->capture_default_str();
  app.add_option("--match_radius_m", o.map.match_radius_m, "radius of the association score S = M/N")
      ->capture_default_str();
  app.add_option("--max_score_points", o.map.max_score_points,
                 "S is estimated on at most this many of the observation's points (0: all)")->capture_default_str();
  app.add_option("--min_overlap_score", o.map.min_overlap_score, "S below this is no match")->capture_default_str();
  app.add_option("--duplicate_overlap", o.map.duplicate_overlap,
                 "same-class objects whose boxes intersect by this share of the smaller box merge (0: off)")
      ->capture_default_str();
  app.add_option("--box_inflation_m", o.map.box_inflation_m, "candidate boxes must overlap after growing by this")
      ->capture_default_str();
  app.add_option("--covisibility_frames", o.map.covisibility_frames,
                 "candidates: objects observed in the last this many frames")->capture_default_str();
  app.add_flag("--require_same_class", o.map.require_same_class, "candidates must have the observation's class");
  app.add_option("--map_voxel_size_m", o.map.voxel_size_m, "re-voxelization of a merged object's cloud")
      ->capture_default_str();
  app.add_option("--max_measurement_probability", o.map.max_measurement_probability,
                 "Bayes class update: an observation's score is capped here")->capture_default_str();
  app.add_option("--removal_probability", o.map.removal_probability,
                 "objects whose existence probability falls below this are removed")->capture_default_str();
  app.add_option("--z_low_quantile", o.map.box.z_low_quantile, "box bottom: this quantile of the points' z")
      ->capture_default_str();
  app.add_option("--z_high_quantile", o.map.box.z_high_quantile, "box top: this quantile of the points' z")
      ->capture_default_str();
  app.add_option("--min_iou", o.tracker.min_iou, "tracker: 3D IoU at or above which a box matches a track")
      ->capture_default_str();
  app.add_option("--max_center_distance_m", o.tracker.max_center_distance_m,
                 "tracker: centres this close match without overlap")->capture_default_str();
  app.add_option("--birth_hits", o.tracker.birth_hits, "tracker: hits before a track is reported")
      ->capture_default_str();
  app.add_option("--death_misses", o.tracker.death_misses, "tracker: in-view frames without a box before a track ends")
      ->capture_default_str();
  app.add_option("--dynamic_displacement_m", o.dynamic_displacement_m,
                 "an object is dynamic when its tracked centre was more than this outside its accumulated box")->capture_default_str();
  app.add_option("--min_observations", o.min_observations, "objects observed fewer times are not written")
      ->capture_default_str();
  app.add_option("--dynamic_vacated_share", o.dynamic_vacated_share,
                 "... or dynamic when the depth sees through this share of its seen points")->capture_default_str();
  app.add_option("--dynamic_min_frames", o.dynamic_min_frames, "... in at least this many frames")
      ->capture_default_str();
  app.add_option("--support_classes", o.support_classes, "classes whose pixels give the floor height")
      ->capture_default_str();
  app.add_option("--support_bin_m", o.support.bin_m, "support: height of the evidence bins")->capture_default_str();
  app.add_option("--support_min_frames", o.support.min_observed_frames,
                 "support: a bin observed (free or another surface) in this many frames blocks")
      ->capture_default_str();
  app.add_option("--crf_weight", o.crf.pairwise_weight, "co-occurrence CRF: weight of the pairwise (PMI) term")
      ->capture_default_str();
  app.add_option("--crf_radius_m", o.crf.neighbour_radius_m, "co-occurrence CRF: objects this close are neighbours")
      ->capture_default_str();
  app.add_option("--crf_iterations", o.crf.iterations, "co-occurrence CRF: mean-field rounds")->capture_default_str();
}

int Main(int argc, char** argv) {
  using namespace semslam;
  tools::ToolMain tool("map_objects", argc, argv);
  MapObjectsOptions o;
  // The codec header is included before tool_common.h, so PreloadConfig finds its LoadConfig.
  if (Status s = tool.PreloadConfig(&o); !s.ok()) return tool.Fail(s);
  CLI::App app{"Build an object map (classes, gravity-aligned 3D boxes, points) from RGB-D frames and instance "
               "masks, track the boxes with a Kalman filter, and write objects.json, objects.ply, boxes.ply and "
               "tracks.txt into --out."};
  tool.AddStandardFlags(app);
  std::string dataset = o.dataset.string(), trajectory = o.trajectory.string(), transform = o.transform.string();
  std::string segmentation = o.segmentation_dir.string(), out = o.out_dir.string();
  std::string cooccurrence = o.cooccurrence.string();
  app.add_option("--cooccurrence", cooccurrence, "class-pair count table (CSV, e.g. configs/objects/"
                 "cooccurrence_synth.csv): correct the objects' classes with the co-occurrence CRF (off without)");
  app.add_option("--dataset", dataset, "dataset folder (any layout datasets::OpenDataset reads)")
      ->required(o.dataset.empty());
  app.add_option("--layout", o.layout, "dataset layout, or auto")->capture_default_str();
  app.add_option("--segmentation", segmentation,
                 "segmentation folder: labels/<frame>.png, instances/<frame>.png, labels.csv (segment output or "
                 "the generator's dataset folder)")
      ->required(o.segmentation_dir.empty());
  app.add_option("--trajectory", trajectory,
                 "world_from_cam trajectory matched by stamp; default: the dataset's ground truth");
  app.add_option("--transform", transform, "4x4 transform applied to every --trajectory pose (as fuse_tsdf)");
  app.add_option("--max_time_diff_s", o.max_pose_time_diff_s, "largest pose gap a frame may take its pose from")
      ->capture_default_str();
  app.add_flag("--skip_unposed_frames", o.skip_unposed_frames, "skip frames the trajectory does not cover");
  app.add_flag(
      "--skip_bad_frames", o.skip_bad_frames,
      "leave out frames whose colour or depth image is missing, corrupt or of the wrong type or size (a warning "
      "naming the file each; run.json results.skipped_frames lists them) instead of failing");
  app.add_option("--out", out, "output folder")->required(o.out_dir.empty());
  app.add_option("--first_frame", o.first_frame, "first frame index")->capture_default_str();
  app.add_option("--stride", o.stride, "use every n-th frame")->capture_default_str();
  app.add_option("--max_frames", o.max_frames, "at most this many frames (0: all)")->capture_default_str();
  app.add_option("--min_depth_m", o.min_depth_m, "ignore depth below")->capture_default_str();
  app.add_option("--max_depth_m", o.max_depth_m, "ignore depth above")->capture_default_str();
  app.add_option("--depth_units_per_metre", o.depth_units_per_metre,
                 "override the dataset's raw depth units per metre (0: the dataset's)")->capture_default_str();
  app.add_option("--prefetch_frames", o.prefetch_frames, "frames decoded ahead in a separate thread (0: none)")
      ->capture_default_str();
  app.add_flag("--ascii", o.ascii_ply, "ASCII PLY instead of binary");
  bool no_support = !o.support.enabled;
  app.add_flag("--no_support", no_support,
               "boxes of the points only (default: a box's bottom is lowered to its support through space never "
               "observed)");
  AddMapObjectsAlgorithmFlags(app, o);
  if (const int code = tool.Parse(app); code >= 0) return code;
  o.dataset = dataset;
  o.trajectory = trajectory;
  o.transform = transform;
  o.segmentation_dir = segmentation;
  o.out_dir = out;
  o.cooccurrence = cooccurrence;
  o.support.enabled = !no_support;
  return tool.Exit(pipeline::RunMapObjectsTool(o, tool.context()));
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("map_objects", argc, argv, Main); }
