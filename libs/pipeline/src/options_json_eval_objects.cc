// to/from JSON of eval_objects' options (libs/eval object_eval.h) and its summary (semslam_pipeline;
// map_objects' are options_json_objects.cc, in semslam_pipeline_objects).
#include "options_json.h"

namespace semslam::eval {

SEMSLAM_JSON_DEFINE_FIELDS(ObjectDetectionOptions, iou_thresholds, error_iou, elongated_ratio, classes)
SEMSLAM_JSON_DEFINE_FIELDS(TrackingOptions, iou_threshold, max_time_diff_s, class_aware, static_motion_m)
SEMSLAM_JSON_DEFINE_FIELDS(EvalObjectsOptions, est_path, gt_path, tracks_path, gt_tracks_path, dataset, out_dir,
                           detection, tracking, table_formats)

// run.json "results" of eval_objects: detection (per class and means, box errors), tracking (or
// null), outputs. Elsewhere in run.json: the resolved GT paths (inputs), timings.
void to_json(nlohmann::json& j, const EvalObjectsSummary& s) {
  const ObjectDetectionResult& d = s.detection;
  nlohmann::json classes = nlohmann::json::array();
  for (const ClassDetection& c : d.classes)
    classes.push_back({{"class", c.class_name},
                       {"gt", c.gt},
                       {"detections", c.detections},
                       {"ap", c.ap},
                       {"ar", c.ar},
                       {"true_positives", c.true_positives}});
  nlohmann::json detection = {{"iou_thresholds", d.iou_thresholds},
                              {"classes", classes},
                              {"map", d.map},
                              {"mar", d.mar},
                              {"classes_with_gt", d.classes_with_gt},
                              {"error_iou", d.error_iou},
                              {"matched", d.matched},
                              {"matched_elongated", d.matched_elongated},
                              {"mean_center_error_m", d.mean_center_error_m},
                              {"mean_yaw_error_deg", d.mean_yaw_error_deg},
                              {"mean_yaw_error_elongated_deg", d.mean_yaw_error_elongated_deg}};
  nlohmann::json tracking = nullptr;
  if (s.tracking) {
    const TrackingResult& m = *s.tracking;
    tracking = {{"frames", m.frames},
                {"gt_boxes", m.gt_boxes},
                {"est_boxes", m.est_boxes},
                {"est_boxes_unmatched_stamp", m.est_boxes_unmatched_stamp},
                {"gt_ids", m.gt_ids},
                {"track_ids", m.track_ids},
                {"matches", m.matches},
                {"false_negatives", m.false_negatives},
                {"false_positives", m.false_positives},
                {"id_switches", m.id_switches},
                {"fragmentations", m.fragmentations},
                {"mota", m.mota},
                {"motp_iou", m.motp_iou},
                {"idtp", m.idtp},
                {"idfp", m.idfp},
                {"idfn", m.idfn},
                {"idf1", m.idf1},
                {"idp", m.idp},
                {"idr", m.idr},
                {"jitter_objects", m.jitter_objects},
                {"jitter_center_m", m.jitter_center_m},
                {"jitter_size_m", m.jitter_size_m}};
  }
  nlohmann::json outputs = nlohmann::json::array();
  for (const auto& p : s.written) outputs.push_back(p.string());
  j = {{"detection", detection}, {"tracking", tracking}, {"outputs", outputs}};
}

}  // namespace semslam::eval
