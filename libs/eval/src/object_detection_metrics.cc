// 3D detection AP / AR and box errors (object_metrics.h).
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "semslam/eval/object_metrics.h"

namespace semslam::eval {
namespace {

constexpr double kDetectionRadToDeg = 180.0 / M_PI;

bool DetectionIouValid(double t) { return std::isfinite(t) && t > 0 && t <= 1; }

// One class's detections (sorted by descending score, stable) against its GT boxes at one IoU.
struct DetectionClassMatch {
  std::vector<int> gt_of_detection;  // matched GT index or -1 (false positive)
};

DetectionClassMatch MatchDetectionClass(const std::vector<const io::MapObjectRecord*>& dets,
                                        const std::vector<const io::MapObjectRecord*>& gts, double threshold) {
  DetectionClassMatch m;
  std::vector<bool> taken(gts.size(), false);
  for (const io::MapObjectRecord* d : dets) {
    double best = -1;
    int best_gt = -1;
    for (size_t g = 0; g < gts.size(); ++g) {
      const double iou = BoxIoU(d->box, gts[g]->box);
      if (iou > best) best = iou, best_gt = static_cast<int>(g);
    }
    if (best_gt >= 0 && best >= threshold && !taken[best_gt]) {
      taken[best_gt] = true;
      m.gt_of_detection.push_back(best_gt);
    } else {
      m.gt_of_detection.push_back(-1);
    }
  }
  return m;
}

// AP, AR and true positives of one class's match (gt > 0).
void DetectionCurve(const DetectionClassMatch& m, int64_t gt, double* ap, double* ar, int64_t* tp_out) {
  std::vector<double> recall, precision;
  int64_t tp = 0, fp = 0;
  for (int g : m.gt_of_detection) {
    (g >= 0 ? tp : fp) += 1;
    recall.push_back(static_cast<double>(tp) / static_cast<double>(gt));
    precision.push_back(static_cast<double>(tp) / static_cast<double>(tp + fp));
  }
  *ap = AllPointsAveragePrecision(recall, precision);
  *ar = static_cast<double>(tp) / static_cast<double>(gt);
  *tp_out = tp;
}

void AddDetectionErrors(const ObjectDetectionOptions& o, const std::vector<const io::MapObjectRecord*>& dets,
                        const std::vector<const io::MapObjectRecord*>& gts, const DetectionClassMatch& m,
                        ObjectDetectionResult* r, double* sum_center, double* sum_yaw, double* sum_yaw_elongated) {
  for (size_t k = 0; k < dets.size(); ++k) {
    const int g = m.gt_of_detection[k];
    if (g < 0) continue;
    const OrientedBox3& e = dets[k]->box;
    const OrientedBox3& t = gts[g]->box;
    const double yaw_deg = BoxOrientationError(e, t) * kDetectionRadToDeg;
    ++r->matched;
    *sum_center += (e.center - t.center).norm();
    *sum_yaw += yaw_deg;
    const double lo = std::min(t.size.x(), t.size.y()), hi = std::max(t.size.x(), t.size.y());
    if (hi >= o.elongated_ratio * lo) {
      ++r->matched_elongated;
      *sum_yaw_elongated += yaw_deg;
    }
  }
}

// The per-object rows of one class at error_iou (ObjectBoxMatch): each GT box, then each
// detection that matched none.
void AddDetectionMatches(const std::string& name, const std::vector<const io::MapObjectRecord*>& dets,
                         const std::vector<const io::MapObjectRecord*>& gts, const DetectionClassMatch& m,
                         std::vector<ObjectBoxMatch>* gt_rows, std::vector<ObjectBoxMatch>* fp_rows) {
  const auto best_of = [](const io::MapObjectRecord& a, const std::vector<const io::MapObjectRecord*>& others,
                          double* best_iou) -> const io::MapObjectRecord* {
    const io::MapObjectRecord* best = nullptr;
    *best_iou = 0;
    for (const io::MapObjectRecord* o : others) {
      const double iou = BoxIoU(a.box, o->box);
      if (iou > *best_iou) *best_iou = iou, best = o;
    }
    return best;
  };
  for (size_t g = 0; g < gts.size(); ++g) {
    ObjectBoxMatch row;
    row.class_name = name;
    row.gt_id = gts[g]->id;
    row.gt_box = gts[g]->box;
    const auto it = std::find(m.gt_of_detection.begin(), m.gt_of_detection.end(), static_cast<int>(g));
    const io::MapObjectRecord* est = nullptr;
    if (it != m.gt_of_detection.end()) {
      row.kind = "tp";
      est = dets[static_cast<size_t>(it - m.gt_of_detection.begin())];
      row.iou = BoxIoU(est->box, gts[g]->box);
    } else {
      row.kind = "missed";
      est = best_of(*gts[g], dets, &row.iou);
    }
    if (est != nullptr) row.est_id = est->id, row.est_box = est->box;
    gt_rows->push_back(std::move(row));
  }
  for (size_t k = 0; k < dets.size(); ++k) {
    if (m.gt_of_detection[k] >= 0) continue;
    ObjectBoxMatch row;
    row.kind = "fp";
    row.class_name = name;
    row.est_id = dets[k]->id;
    row.est_box = dets[k]->box;
    if (const io::MapObjectRecord* gt = best_of(*dets[k], gts, &row.iou)) row.gt_id = gt->id, row.gt_box = gt->box;
    fp_rows->push_back(std::move(row));
  }
}

}  // namespace

Status ObjectDetectionOptions::Check() const {
  if (iou_thresholds.empty()) return InvalidArgument("--iou_thresholds: at least one threshold");
  for (double t : iou_thresholds)
    if (!DetectionIouValid(t)) return InvalidArgument("--iou_thresholds: each must be in (0, 1]");
  if (!DetectionIouValid(error_iou)) return InvalidArgument("--error_iou must be in (0, 1]");
  if (!(std::isfinite(elongated_ratio) && elongated_ratio >= 1))
    return InvalidArgument("--elongated_ratio must be >= 1");
  return Status::Ok();
}

double AllPointsAveragePrecision(const std::vector<double>& recall, const std::vector<double>& precision) {
  // VOC 2010+ (VoteNet voc_ap, use_07_metric=False): sentinels, monotone envelope, sum over steps.
  std::vector<double> mrec{0.0}, mpre{0.0};
  mrec.insert(mrec.end(), recall.begin(), recall.end());
  mpre.insert(mpre.end(), precision.begin(), precision.end());
  mrec.push_back(1.0);
  mpre.push_back(0.0);
  for (size_t i = mpre.size() - 1; i > 0; --i) mpre[i - 1] = std::max(mpre[i - 1], mpre[i]);
  double ap = 0;
  for (size_t i = 1; i < mrec.size(); ++i)
    if (mrec[i] != mrec[i - 1]) ap += (mrec[i] - mrec[i - 1]) * mpre[i];
  return ap;
}

Expected<ObjectDetectionResult> EvaluateObjectDetection(const std::vector<io::MapObjectRecord>& estimate,
                                                        const std::vector<io::MapObjectRecord>& truth,
                                                        const ObjectDetectionOptions& o) {
  SEMSLAM_RETURN_IF_ERROR(o.Check());
  for (const auto* list : {&estimate, &truth})
    for (const io::MapObjectRecord& r : *list)
      if (!r.box.IsValid() || !std::isfinite(r.score))
        return InvalidArgument("object " + std::to_string(r.id) + " ('" + r.class_name +
                               "'): box or score not finite, or a negative size");
  std::set<std::string> names(o.classes.begin(), o.classes.end());
  if (names.empty())
    for (const io::MapObjectRecord& g : truth) names.insert(g.class_name);
  ObjectDetectionResult r;
  r.iou_thresholds = o.iou_thresholds;
  r.error_iou = o.error_iou;
  const size_t nt = o.iou_thresholds.size();
  r.map.assign(nt, 0.0);
  r.mar.assign(nt, 0.0);
  double sum_center = 0, sum_yaw = 0, sum_yaw_elongated = 0;
  std::vector<ObjectBoxMatch> fp_rows;
  for (const std::string& name : names) {
    std::vector<const io::MapObjectRecord*> dets, gts;
    for (const io::MapObjectRecord& d : estimate)
      if (d.class_name == name) dets.push_back(&d);
    for (const io::MapObjectRecord& g : truth)
      if (g.class_name == name) gts.push_back(&g);
    std::stable_sort(dets.begin(), dets.end(),
                     [](const io::MapObjectRecord* a, const io::MapObjectRecord* b) { return a->score > b->score; });
    ClassDetection c;
    c.class_name = name;
    c.gt = static_cast<int64_t>(gts.size());
    c.detections = static_cast<int64_t>(dets.size());
    c.ap.assign(nt, 0.0);
    c.ar.assign(nt, 0.0);
    c.true_positives.assign(nt, 0);
    for (size_t t = 0; t < nt && c.gt > 0; ++t) {
      const DetectionClassMatch m = MatchDetectionClass(dets, gts, o.iou_thresholds[t]);
      DetectionCurve(m, c.gt, &c.ap[t], &c.ar[t], &c.true_positives[t]);
      r.map[t] += c.ap[t];
      r.mar[t] += c.ar[t];
    }
    const DetectionClassMatch at_error_iou = MatchDetectionClass(dets, gts, o.error_iou);
    if (c.gt > 0) {
      ++r.classes_with_gt;
      AddDetectionErrors(o, dets, gts, at_error_iou, &r, &sum_center, &sum_yaw, &sum_yaw_elongated);
    }
    AddDetectionMatches(name, dets, gts, at_error_iou, &r.matches, &fp_rows);
    r.classes.push_back(std::move(c));
  }
  r.matches.insert(r.matches.end(), fp_rows.begin(), fp_rows.end());
  for (size_t t = 0; t < nt && r.classes_with_gt > 0; ++t) {
    r.map[t] /= r.classes_with_gt;
    r.mar[t] /= r.classes_with_gt;
  }
  if (r.matched > 0) {
    r.mean_center_error_m = sum_center / static_cast<double>(r.matched);
    r.mean_yaw_error_deg = sum_yaw / static_cast<double>(r.matched);
  }
  if (r.matched_elongated > 0)
    r.mean_yaw_error_elongated_deg = sum_yaw_elongated / static_cast<double>(r.matched_elongated);
  return r;
}

}  // namespace semslam::eval
