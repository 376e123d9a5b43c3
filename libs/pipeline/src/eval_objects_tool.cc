#include "semslam/pipeline/eval_objects_tool.h"

#include <iostream>

#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/logging.h"
#include "semslam/core/timer.h"

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;

void PrintEvalObjectsSummary(const eval::EvalObjectsSummary& s, const fs::path& out_dir) {
  const eval::ObjectDetectionResult& d = s.detection;
  for (size_t t = 0; t < d.iou_thresholds.size(); ++t)
    std::cout << "mAP@" << d.iou_thresholds[t] << " " << d.map[t] << "  mAR@" << d.iou_thresholds[t] << " "
              << d.mar[t] << "  (" << d.classes_with_gt << " classes)\n";
  std::cout << "matched@" << d.error_iou << " " << d.matched << "  centre error " << d.mean_center_error_m
            << " m  yaw error " << d.mean_yaw_error_deg << " deg (elongated " << d.mean_yaw_error_elongated_deg
            << " deg)\n";
  if (s.tracking)
    std::cout << "MOTA " << s.tracking->mota << "  MOTP(IoU) " << s.tracking->motp_iou << "  IDF1 "
              << s.tracking->idf1 << "  ID switches " << s.tracking->id_switches << "  jitter "
              << s.tracking->jitter_center_m << " m\n";
  std::cout << "wrote " << (out_dir / "objects_metrics.md").string() << std::endl;
}

// Evaluates into `dir` (the staging folder) and writes run.json there; run.json records `o` as given.
Expected<eval::EvalObjectsSummary> EvalObjectsAndRecord(const eval::EvalObjectsOptions& o, const fs::path& dir,
                                                        const ToolContext& context) {
  Stopwatch total;
  eval::EvalObjectsOptions staged = o;
  staged.out_dir = dir;
  SEMSLAM_ASSIGN_OR_RETURN(eval::EvalObjectsSummary s, eval::RunEvalObjects(staged));
  for (auto& p : s.written) p = Unstaged(p, dir, o.out_dir);
  RunRecord record;
  record.options = o;
  record.inputs = {{"est", o.est_path.string()}, {"gt", s.gt_path.string()}};
  if (!o.tracks_path.empty()) {
    record.inputs["tracks"] = o.tracks_path.string();
    record.inputs["gt_tracks"] = s.gt_tracks_path.string();
  }
  if (!o.dataset.empty()) record.inputs["dataset"] = o.dataset.string();
  record.results = s;
  record.timings = {{"total_s", total.ElapsedSeconds()}};
  record.warnings = s.warnings;
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return s;
}

}  // namespace

Expected<eval::EvalObjectsSummary> RunEvalObjectsTool(const eval::EvalObjectsOptions& options,
                                                      const ToolContext& context) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  SEMSLAM_ASSIGN_OR_RETURN(eval::EvalObjectsSummary s, RunStaged(options.out_dir, context, [&](const fs::path& dir) {
                             return EvalObjectsAndRecord(options, dir, context);
                           }));
  for (const std::string& w : s.warnings) SEMSLAM_LOG_WARN("eval_objects: {}", w);
  if (!context.quiet) PrintEvalObjectsSummary(s, options.out_dir);
  return s;
}

}  // namespace semslam::pipeline
