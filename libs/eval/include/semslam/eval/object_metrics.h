// Object-map metrics (issue 19 item 7; docs/tools/eval_objects.md): pure functions over the
// object-map codec's structs (io/object_map_io.h), no I/O.
//   3D detection   AP / AR per class at 3D IoU thresholds (default 0.25 and 0.5), the SUN RGB-D /
//                  VoteNet protocol (eval_det_cls): detections of a class sorted by descending
//                  score (ties: file order), each matched to the GT box of its class with the
//                  highest IoU; a true positive when that IoU >= the threshold and that GT box is
//                  not matched yet, else a false positive (a duplicate stays a false positive even
//                  when another GT box would overlap). AP is the area under the precision-recall
//                  curve with all-points interpolation (VOC 2010+, VoteNet's use_07_metric=False):
//                  precision made monotone from the right, summed over the recall steps. AR is the
//                  recall with every detection. mAP / mAR: the mean over the evaluated classes
//                  that have GT boxes (a class with detections but no GT adds no term).
//   box errors     of the true positives at error_iou (default 0.25): mean centre distance (m)
//                  and mean BoxYawError (deg; all matches, and the matches whose GT footprint is
//                  elongated: longer side >= elongated_ratio x shorter side).
//   CLEAR-MOT      tracks (per-frame boxes with ids) against GT tracks, frame by frame: the
//                  frames are the GT's stamps; an estimated box belongs to the GT frame with the
//                  nearest stamp within max_time_diff_s (else it is not evaluated, counted in
//                  est_boxes_unmatched_stamp). Per frame, the previous frame's correspondences are
//                  kept while their IoU >= iou_threshold, the rest are assigned by Hungarian
//                  (min sum of 1 - IoU over pairs with IoU >= iou_threshold, same class when
//                  class_aware). MOTA = 1 - (FN + FP + IDSW) / GT boxes; MOTP = mean IoU of the
//                  matches (higher is better); an ID switch: a GT id matched to a track other than
//                  the one it was last matched to; a fragmentation: a GT trajectory's matched run
//                  interrupted (runs of matched frames - 1, per GT id).
//   IDF1           Ristani et al. 2016: one global min-cost bipartite matching of GT ids to track
//                  ids (maximising IDTP = frames where the pair overlaps with IoU >= threshold);
//                  IDFN = GT boxes - IDTP, IDFP = estimated boxes - IDTP,
//                  IDF1 = 2 IDTP / (2 IDTP + IDFP + IDFN).
//   jitter         per static GT object (its GT centre never farther than static_motion_m from
//                  its first centre) with >= 2 CLEAR-MOT matches: the standard deviation of the
//                  matched centres (sqrt of the mean squared distance to their mean, m) and of the
//                  sizes (the same over the size vectors); the mean over those objects.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "semslam/core/status.h"
#include "semslam/io/object_map_io.h"
#include "semslam/io/table.h"

namespace semslam::eval {

struct ObjectDetectionOptions {
  std::vector<double> iou_thresholds = {0.25, 0.5};  // each in (0, 1]
  double error_iou = 0.25;                           // box errors of the true positives at this IoU
  double elongated_ratio = 1.2;                      // footprint long / short side of an "elongated" GT box
  // Evaluated classes; empty: every class of the GT. Detections of other classes are ignored.
  std::vector<std::string> classes;

  Status Check() const;  // errors name the option
};

struct ClassDetection {
  std::string class_name;
  int64_t gt = 0, detections = 0;
  std::vector<double> ap, ar;  // per threshold, in ObjectDetectionOptions::iou_thresholds order
  std::vector<int64_t> true_positives;
};

// One row of the per-object breakdown at error_iou (eval_objects' objects_matches table): a GT
// box with the detection matched to it ("tp"), a GT box no detection matched ("missed", est_id its
// highest-IoU detection of the class, -1 when none overlaps), or a detection matched to no GT box
// ("fp", gt_id its highest-IoU GT box of the class, -1 when none overlaps).
struct ObjectBoxMatch {
  std::string kind;  // tp, missed, fp
  std::string class_name;
  int64_t gt_id = -1, est_id = -1;
  double iou = 0;  // of the pair (0 when one side is -1)
  OrientedBox3 gt_box, est_box;
};

struct ObjectDetectionResult {
  std::vector<double> iou_thresholds;
  std::vector<ClassDetection> classes;  // the evaluated classes, sorted by name
  std::vector<double> map, mar;         // per threshold, over the classes with gt > 0 (0 when none)
  int classes_with_gt = 0;
  // True positives at error_iou and their errors (0 when there are none).
  double error_iou = 0.25;
  int64_t matched = 0, matched_elongated = 0;
  double mean_center_error_m = 0, mean_yaw_error_deg = 0, mean_yaw_error_elongated_deg = 0;
  // Per GT box and per unmatched detection of the evaluated classes at error_iou: GT boxes by
  // class and file order, then the false positives by class and descending score.
  std::vector<ObjectBoxMatch> matches;
};

// VOC all-points AP of a precision-recall curve (recall non-decreasing, same lengths).
double AllPointsAveragePrecision(const std::vector<double>& recall, const std::vector<double>& precision);

Expected<ObjectDetectionResult> EvaluateObjectDetection(const std::vector<io::MapObjectRecord>& estimate,
                                                        const std::vector<io::MapObjectRecord>& truth,
                                                        const ObjectDetectionOptions& options = {});

struct TrackingOptions {
  double iou_threshold = 0.25;    // a match needs IoU >= this
  double max_time_diff_s = 0.02;  // an estimated box's stamp to its GT frame's stamp
  bool class_aware = true;        // matches only between boxes of the same class
  double static_motion_m = 0.05;  // a GT object is static while its centre stays this close

  Status Check() const;
};

struct TrackingResult {
  int64_t frames = 0, gt_boxes = 0, est_boxes = 0, est_boxes_unmatched_stamp = 0;
  int64_t gt_ids = 0, track_ids = 0;
  int64_t matches = 0, false_negatives = 0, false_positives = 0, id_switches = 0, fragmentations = 0;
  double mota = 0, motp_iou = 0;  // MOTA (1 with no GT boxes only when nothing was estimated either)
  int64_t idtp = 0, idfp = 0, idfn = 0;
  double idf1 = 0, idp = 0, idr = 0;
  // Jitter of static GT objects (0 when none qualifies).
  int64_t jitter_objects = 0;
  double jitter_center_m = 0, jitter_size_m = 0;
};

Expected<TrackingResult> EvaluateTracking(const std::vector<io::TrackedBox>& estimate,
                                          const std::vector<io::TrackedBox>& truth,
                                          const TrackingOptions& options = {});

// Result tables (io/table.h): detection per class (class, gt, detections, AP@t, AR@t, ...) with a
// last row "mean" (mAP, mAR over classes with GT); summary (metric, value) rows of the box errors
// and, when `tracking` is given, the MOT metrics.
io::ResultTable ObjectDetectionTable(const ObjectDetectionResult& r);
io::ResultTable ObjectSummaryTable(const ObjectDetectionResult& r, const TrackingResult* tracking);
// The per-object breakdown (ObjectDetectionResult::matches): kind, class, gt_id, est_id, iou,
// center_error_m, yaw_error_deg (BoxOrientationError), bottom_error_m and top_error_m (estimated
// minus GT z of the box's bottom / top face), then gt_ and est_ cx, cy, cz, dx, dy, dz, yaw_deg
// (empty cells where a side is missing).
io::ResultTable ObjectMatchTable(const ObjectDetectionResult& r);

}  // namespace semslam::eval
