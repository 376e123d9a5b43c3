// eval_objects: object-map metrics against ground truth (docs/tools/eval_objects.md):
//   eval_objects --est objects.json --gt gt_objects.json [--tracks tracks.txt --gt_tracks gt_tracks.txt] --out DIR
//   eval_objects --est objects.json --dataset SYNTH_DIR [--tracks tracks.txt] --out DIR
// writes DIR/objects_metrics.{md,csv,json} (mAP/mAR at 3D IoU 0.25 / 0.5, box errors, MOTA, MOTP,
// IDF1, ID switches, jitter), DIR/objects_classes.* (per class) and DIR/run.json.
//   eval_objects --compare RUN_DIR... [--baseline compare_table.json --max_regression PCT] --out DIR
// merges earlier runs into one table and gates it (exit 4 naming method, sequence and metric).
#include <string>

#include "semslam/pipeline/eval_objects_tool.h"
#include "semslam/tools/tool_common.h"

namespace {

int Main(int argc, char** argv) {
  using namespace semslam;
  tools::ToolMain tool("eval_objects", argc, argv);
  eval::EvalObjectsOptions o;
  if (Status s = tool.PreloadConfig(&o); !s.ok()) return tool.Fail(s);
  std::string est = o.est_path.string(), gt = o.gt_path.string(), tracks = o.tracks_path.string();
  std::string gt_tracks = o.gt_tracks_path.string(), dataset = o.dataset.string(), out = o.out_dir.string();
  bool class_agnostic = false;
  CLI::App app{"3D detection AP/AR (SUN RGB-D / VoteNet protocol), box centre and orientation errors, CLEAR-MOT, "
               "IDF1 and static-object jitter of an object map (objects.json, tracks.txt) against ground truth."};
  tool.AddStandardFlags(app);
  app.add_option("--est", est, "the object map's objects.json (map_objects); required unless --compare");
  app.add_option("--gt", gt, "ground-truth objects.json (default with --dataset: DATASET/gt_objects.json)");
  app.add_option("--tracks", tracks, "tracks.txt to score with CLEAR-MOT / IDF1 / jitter (optional)");
  app.add_option("--gt_tracks", gt_tracks, "ground-truth tracks.txt (default with --dataset: DATASET/gt_tracks.txt)");
  app.add_option("--dataset", dataset, "a `dataset synth` folder: takes gt_objects.json and gt_tracks.txt from it");
  app.add_option("--out", out, "output folder (objects_metrics.*, objects_classes.*, run.json)")
      ->required(o.out_dir.empty());
  app.add_option("--iou_thresholds", o.detection.iou_thresholds, "3D IoU thresholds of AP / AR")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--error_iou", o.detection.error_iou, "centre / orientation errors of the matches at this IoU")
      ->capture_default_str();
  app.add_option("--elongated_ratio", o.detection.elongated_ratio,
                 "a GT footprint this many times longer than wide counts as elongated (its own yaw error)")
      ->capture_default_str();
  app.add_option("--classes", o.detection.classes, "evaluated classes (default: every class of the GT)")
      ->delimiter(',');
  app.add_option("--mot_iou", o.tracking.iou_threshold, "CLEAR-MOT / IDF1 match threshold (3D IoU)")
      ->capture_default_str();
  app.add_option("--max_time_diff_s", o.tracking.max_time_diff_s,
                 "largest stamp difference of a tracked box to its ground-truth frame")
      ->capture_default_str();
  app.add_flag("--class_agnostic", class_agnostic, "tracks match GT boxes of any class (default: same class)");
  app.add_option("--static_motion_m", o.tracking.static_motion_m,
                 "a GT object is static (jitter) while its centre stays this close to its first")
      ->capture_default_str();
  app.add_option("--table_formats", o.table_formats, "table formats of md, csv, json, tex")
      ->delimiter(',')
      ->capture_default_str();
  tools::CompareFlags compare;
  tools::AddCompareFlags(app, &compare,
                         "merge the objects_metrics.json of these eval_objects --out folders (named .../METHOD/SEQUENCE/) "
                         "into one table, then exit");
  if (const int code = tool.Parse(app); code >= 0) return code;
  if (Status s = compare.Check(); !s.ok()) return tool.Fail(s);
  if (!compare.compare.empty())
    return tools::RunCompareRunsMode(tool, pipeline::EvalObjectsRunTable(), compare, out, o.table_formats);
  if (est.empty()) return tool.Fail(InvalidArgument("--est is required (or --compare RUN_DIR... to merge earlier results)"));

  o.est_path = est;
  o.gt_path = gt;
  o.tracks_path = tracks;
  o.gt_tracks_path = gt_tracks;
  o.dataset = dataset;
  o.out_dir = out;
  if (class_agnostic) o.tracking.class_aware = false;
  return tool.Exit(pipeline::RunEvalObjectsTool(o, tool.context()));
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("eval_objects", argc, argv, Main); }
