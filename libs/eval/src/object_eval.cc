// eval_objects' evaluation: inputs, metrics, result tables (object_eval.h).
#include "semslam/eval/object_eval.h"

#include <cmath>
#include <cstdio>

#include "semslam/core/file_util.h"

namespace semslam::eval {
namespace {

namespace fs = std::filesystem;

std::string ObjectEvalThresholdName(double t) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", t);
  return buf;
}

// cx, cy, cz, dx, dy, dz, yaw_deg of a box, or 7 empty cells.
void ObjectEvalBoxCells(const OrientedBox3* b, std::vector<io::TableCell>* row) {
  if (b == nullptr) {
    row->resize(row->size() + 7);
    return;
  }
  for (int k = 0; k < 3; ++k) row->emplace_back(b->center[k]);
  for (int k = 0; k < 3; ++k) row->emplace_back(b->size[k]);
  row->emplace_back(b->yaw * 180.0 / M_PI);
}

}  // namespace

Status EvalObjectsOptions::Check() const {
  if (est_path.empty()) return InvalidArgument("--est: the object map (objects.json) is required");
  if (gt_path.empty() && dataset.empty()) return InvalidArgument("--gt or --dataset: the ground truth is required");
  if (out_dir.empty()) return InvalidArgument("--out is required");
  if (tracks_path.empty() && !gt_tracks_path.empty())
    return InvalidArgument("--gt_tracks needs --tracks (the tracks to score)");
  for (const std::string& f : table_formats)
    if (f != "md" && f != "csv" && f != "json" && f != "tex")
      return InvalidArgument("--table_formats: unknown format '" + f + "' (expected md, csv, json, tex)");
  SEMSLAM_RETURN_IF_ERROR(detection.Check());
  return tracking.Check();
}

EvalObjectsOptions ResolveEvalObjectsInputs(const EvalObjectsOptions& options) {
  EvalObjectsOptions o = options;
  if (!o.dataset.empty()) {
    if (o.gt_path.empty()) o.gt_path = o.dataset / "gt_objects.json";
    if (!o.tracks_path.empty() && o.gt_tracks_path.empty()) o.gt_tracks_path = o.dataset / "gt_tracks.txt";
  }
  return o;
}

io::ResultTable ObjectDetectionTable(const ObjectDetectionResult& r) {
  std::vector<std::string> columns{"class", "gt", "detections"};
  for (double t : r.iou_thresholds) columns.push_back("AP@" + ObjectEvalThresholdName(t));
  for (double t : r.iou_thresholds) columns.push_back("AR@" + ObjectEvalThresholdName(t));
  io::ResultTable table(columns);
  table.title = "3D detection per class (VoteNet protocol, all-points AP)";
  for (const ClassDetection& c : r.classes) {
    std::vector<io::TableCell> row{c.class_name, c.gt, c.detections};
    // Empty cells for a class without GT boxes (AP / AR undefined).
    row.resize(3 + 2 * r.iou_thresholds.size());
    for (size_t t = 0; t < r.iou_thresholds.size() && c.gt > 0; ++t) {
      row[3 + t] = c.ap[t];
      row[3 + r.iou_thresholds.size() + t] = c.ar[t];
    }
    (void)table.AddRow(std::move(row));
  }
  int64_t gt = 0, dets = 0;
  for (const ClassDetection& c : r.classes) gt += c.gt, dets += c.detections;
  std::vector<io::TableCell> mean(3 + 2 * r.iou_thresholds.size());
  mean[0] = std::string("mean"), mean[1] = gt, mean[2] = dets;
  for (size_t t = 0; t < r.iou_thresholds.size(); ++t) {
    mean[3 + t] = r.map[t];
    mean[3 + r.iou_thresholds.size() + t] = r.mar[t];
  }
  (void)table.AddRow(std::move(mean));
  return table;
}

io::ResultTable ObjectSummaryTable(const ObjectDetectionResult& r, const TrackingResult* m) {
  io::ResultTable table({"metric", "value"});
  table.title = "Object map metrics";
  const auto add = [&](const std::string& name, io::TableCell v) { (void)table.AddRow({name, std::move(v)}); };
  add("classes_with_gt", static_cast<int64_t>(r.classes_with_gt));
  for (size_t t = 0; t < r.iou_thresholds.size(); ++t) {
    add("mAP@" + ObjectEvalThresholdName(r.iou_thresholds[t]), r.map[t]);
    add("mAR@" + ObjectEvalThresholdName(r.iou_thresholds[t]), r.mar[t]);
  }
  const std::string at = "@" + ObjectEvalThresholdName(r.error_iou);
  add("matched" + at, r.matched);
  add("mean_center_error_m" + at, r.mean_center_error_m);
  add("mean_yaw_error_deg" + at, r.mean_yaw_error_deg);
  add("matched_elongated" + at, r.matched_elongated);
  add("mean_yaw_error_elongated_deg" + at, r.mean_yaw_error_elongated_deg);
  if (m == nullptr) return table;
  add("frames", m->frames);
  add("gt_boxes", m->gt_boxes);
  add("est_boxes", m->est_boxes);
  add("est_boxes_unmatched_stamp", m->est_boxes_unmatched_stamp);
  add("gt_ids", m->gt_ids);
  add("track_ids", m->track_ids);
  add("mota", m->mota);
  add("motp_iou", m->motp_iou);
  add("matches", m->matches);
  add("false_negatives", m->false_negatives);
  add("false_positives", m->false_positives);
  add("id_switches", m->id_switches);
  add("fragmentations", m->fragmentations);
  add("idf1", m->idf1);
  add("idp", m->idp);
  add("idr", m->idr);
  add("idtp", m->idtp);
  add("idfp", m->idfp);
  add("idfn", m->idfn);
  add("jitter_objects", m->jitter_objects);
  add("jitter_center_m", m->jitter_center_m);
  add("jitter_size_m", m->jitter_size_m);
  return table;
}

io::ResultTable ObjectMatchTable(const ObjectDetectionResult& r) {
  std::vector<std::string> columns{"kind", "class", "gt_id", "est_id", "iou", "center_error_m", "yaw_error_deg",
                                   "bottom_error_m", "top_error_m"};
  for (const char* side : {"gt_", "est_"})
    for (const char* v : {"cx", "cy", "cz", "dx", "dy", "dz", "yaw_deg"}) columns.push_back(std::string(side) + v);
  io::ResultTable table(columns);
  table.title = "Per object at IoU " + ObjectEvalThresholdName(r.error_iou) + " (tp, missed GT box, false positive)";
  for (const ObjectBoxMatch& m : r.matches) {
    const bool both = m.gt_id >= 0 && m.est_id >= 0;
    const OrientedBox3 &g = m.gt_box, &e = m.est_box;
    std::vector<io::TableCell> row{m.kind, m.class_name};
    for (const int64_t id : {m.gt_id, m.est_id}) {
      if (id >= 0) row.emplace_back(id);
      else row.emplace_back();
    }
    row.push_back(m.iou);
    if (both) {
      row.insert(row.end(), {(e.center - g.center).norm(), BoxOrientationError(e, g) * 180.0 / M_PI,
                             (e.center.z() - e.size.z() / 2) - (g.center.z() - g.size.z() / 2),
                             (e.center.z() + e.size.z() / 2) - (g.center.z() + g.size.z() / 2)});
    } else {
      row.resize(row.size() + 4);
    }
    ObjectEvalBoxCells(m.gt_id >= 0 ? &g : nullptr, &row);
    ObjectEvalBoxCells(m.est_id >= 0 ? &e : nullptr, &row);
    (void)table.AddRow(std::move(row));
  }
  return table;
}

Expected<EvalObjectsSummary> RunEvalObjects(const EvalObjectsOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  const EvalObjectsOptions o = ResolveEvalObjectsInputs(options);
  EvalObjectsSummary s;
  s.gt_path = o.gt_path;
  s.gt_tracks_path = o.gt_tracks_path;
  SEMSLAM_ASSIGN_OR_RETURN(const io::ObjectMapFile est, io::ReadObjectMapJson(o.est_path));
  SEMSLAM_ASSIGN_OR_RETURN(const io::ObjectMapFile gt, io::ReadObjectMapJson(o.gt_path));
  Expected<ObjectDetectionResult> detection = EvaluateObjectDetection(est.objects, gt.objects, o.detection);
  if (!detection.ok()) return detection.status().WithContext(o.est_path.string() + " vs " + o.gt_path.string());
  s.detection = *detection;
  if (s.detection.classes_with_gt == 0)
    s.warnings.push_back(o.gt_path.string() + ": no ground-truth object of an evaluated class; mAP is 0");
  if (!o.tracks_path.empty()) {
    if (o.gt_tracks_path.empty())
      return InvalidArgument("--tracks needs --gt_tracks or --dataset (the ground-truth tracks)");
    SEMSLAM_ASSIGN_OR_RETURN(const std::vector<io::TrackedBox> tracks, io::ReadTracksTxt(o.tracks_path));
    SEMSLAM_ASSIGN_OR_RETURN(const std::vector<io::TrackedBox> gt_tracks, io::ReadTracksTxt(o.gt_tracks_path));
    Expected<TrackingResult> tracking = EvaluateTracking(tracks, gt_tracks, o.tracking);
    if (!tracking.ok())
      return tracking.status().WithContext(o.tracks_path.string() + " vs " + o.gt_tracks_path.string());
    const TrackingResult& m = *tracking;
    if (m.est_boxes_unmatched_stamp > 0)
      s.warnings.push_back(o.tracks_path.string() + ": " + std::to_string(m.est_boxes_unmatched_stamp) +
                           " box(es) at stamps with no ground-truth frame within --max_time_diff_s (not scored)");
    s.tracking = m;
  }
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(o.out_dir));
  const io::ResultTable summary = ObjectSummaryTable(s.detection, s.tracking ? &*s.tracking : nullptr);
  const io::ResultTable classes = ObjectDetectionTable(s.detection);
  const io::ResultTable matches = ObjectMatchTable(s.detection);
  for (const std::string& f : o.table_formats) {
    for (const auto& [name, table] : {std::pair<const char*, const io::ResultTable*>{"objects_metrics", &summary},
                                      {"objects_classes", &classes},
                                      {"objects_matches", &matches}}) {
      const fs::path path = o.out_dir / (std::string(name) + "." + f);
      SEMSLAM_RETURN_IF_ERROR(table->Write(path));
      s.written.push_back(path);
    }
  }
  return s;
}

}  // namespace semslam::eval
