// CLEAR-MOT, IDF1 and static-object jitter of tracked boxes (object_metrics.h).
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "semslam/core/assignment.h"
#include "semslam/eval/object_metrics.h"

namespace semslam::eval {
namespace {

// Boxes grouped by GT frame: indices into the truth / estimate lists.
struct TrackingFrames {
  std::vector<double> stamps;
  std::vector<std::vector<size_t>> gt, est;
  int64_t unmatched_stamp = 0;
};

Status TrackingCheckBoxes(const std::vector<io::TrackedBox>& boxes, const std::string& what) {
  for (const io::TrackedBox& b : boxes)
    if (!b.box.IsValid() || !std::isfinite(b.stamp_s))
      return InvalidArgument(what + ": track " + std::to_string(b.track_id) + " at " + std::to_string(b.stamp_s) +
                             " s: box or stamp not finite, or a negative size");
  return Status::Ok();
}

Status TrackingCheckUniqueIds(const std::vector<io::TrackedBox>& boxes, const std::vector<std::vector<size_t>>& frames,
                              const std::vector<double>& stamps, const std::string& what) {
  for (size_t f = 0; f < frames.size(); ++f) {
    std::set<int64_t> ids;
    for (size_t k : frames[f])
      if (!ids.insert(boxes[k].track_id).second)
        return InvalidArgument(what + ": track id " + std::to_string(boxes[k].track_id) + " twice in the frame at " +
                               std::to_string(stamps[f]) + " s");
  }
  return Status::Ok();
}

Expected<TrackingFrames> GroupTrackingFrames(const std::vector<io::TrackedBox>& est,
                                             const std::vector<io::TrackedBox>& gt, double tolerance) {
  TrackingFrames f;
  for (const io::TrackedBox& b : gt) f.stamps.push_back(b.stamp_s);
  std::sort(f.stamps.begin(), f.stamps.end());
  f.stamps.erase(std::unique(f.stamps.begin(), f.stamps.end()), f.stamps.end());
  f.gt.resize(f.stamps.size());
  f.est.resize(f.stamps.size());
  for (size_t k = 0; k < gt.size(); ++k) {
    const size_t i = std::lower_bound(f.stamps.begin(), f.stamps.end(), gt[k].stamp_s) - f.stamps.begin();
    f.gt[i].push_back(k);
  }
  for (size_t k = 0; k < est.size(); ++k) {
    const double t = est[k].stamp_s;
    const size_t hi = std::lower_bound(f.stamps.begin(), f.stamps.end(), t) - f.stamps.begin();
    int best = -1;
    double best_dt = tolerance;
    for (size_t i : {hi == 0 ? hi : hi - 1, hi}) {
      if (i >= f.stamps.size()) continue;
      const double dt = std::abs(f.stamps[i] - t);
      if (dt <= best_dt && (best < 0 || dt < best_dt)) best = static_cast<int>(i), best_dt = dt;
    }
    if (best < 0) ++f.unmatched_stamp;
    else f.est[best].push_back(k);
  }
  SEMSLAM_RETURN_IF_ERROR(TrackingCheckUniqueIds(gt, f.gt, f.stamps, "ground-truth tracks"));
  SEMSLAM_RETURN_IF_ERROR(TrackingCheckUniqueIds(est, f.est, f.stamps, "tracks"));
  return f;
}

bool TrackingPairAllowed(const io::TrackedBox& g, const io::TrackedBox& e, const TrackingOptions& o, double* iou) {
  if (o.class_aware && g.class_name != e.class_name) return false;
  *iou = BoxIoU(g.box, e.box);
  return *iou >= o.iou_threshold;
}

// Per GT id over the sequence: whether matched in each frame it is present, and its matched boxes.
struct TrackingGtHistory {
  std::vector<bool> matched;
  std::vector<OrientedBox3> gt_boxes, est_boxes;
  bool has_last = false;
  int64_t last_track = 0;
};

// One frame of CLEAR-MOT: keeps the previous frame's correspondences that still hold, assigns the
// rest by Hungarian (cost 1 - IoU), counts matches, misses, false positives and ID switches.
void TrackingMatchFrame(const std::vector<io::TrackedBox>& est, const std::vector<io::TrackedBox>& gt,
                        const std::vector<size_t>& gi, const std::vector<size_t>& ei, const TrackingOptions& o,
                        std::map<int64_t, int64_t>* previous, std::map<int64_t, TrackingGtHistory>* history,
                        TrackingResult* r, double* iou_sum) {
  std::vector<int> match(gi.size(), -1);
  std::vector<double> match_iou(gi.size(), 0);
  std::vector<bool> est_used(ei.size(), false);
  for (size_t a = 0; a < gi.size(); ++a) {
    const auto it = previous->find(gt[gi[a]].track_id);
    if (it == previous->end()) continue;
    for (size_t b = 0; b < ei.size(); ++b) {
      double iou = 0;
      if (!est_used[b] && est[ei[b]].track_id == it->second && TrackingPairAllowed(gt[gi[a]], est[ei[b]], o, &iou)) {
        match[a] = static_cast<int>(b), match_iou[a] = iou, est_used[b] = true;
        break;
      }
    }
  }
  std::vector<size_t> rows, cols;
  for (size_t a = 0; a < gi.size(); ++a)
    if (match[a] < 0) rows.push_back(a);
  for (size_t b = 0; b < ei.size(); ++b)
    if (!est_used[b]) cols.push_back(b);
  std::vector<std::vector<double>> cost(rows.size(), std::vector<double>(cols.size(), 0));
  std::vector<std::vector<bool>> allowed(rows.size(), std::vector<bool>(cols.size(), false));
  std::vector<std::vector<double>> ious = cost;
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < cols.size(); ++j) {
      allowed[i][j] = TrackingPairAllowed(gt[gi[rows[i]]], est[ei[cols[j]]], o, &ious[i][j]);
      cost[i][j] = 1.0 - ious[i][j];
    }
  const std::vector<int> assigned = MinCostAssignment(cost, allowed);
  for (size_t i = 0; i < rows.size(); ++i)
    if (assigned[i] >= 0) match[rows[i]] = static_cast<int>(cols[assigned[i]]), match_iou[rows[i]] = ious[i][assigned[i]];
  previous->clear();
  for (size_t a = 0; a < gi.size(); ++a) {
    const io::TrackedBox& g = gt[gi[a]];
    TrackingGtHistory& h = (*history)[g.track_id];
    h.matched.push_back(match[a] >= 0);
    if (match[a] < 0) {
      ++r->false_negatives;
      continue;
    }
    const io::TrackedBox& e = est[ei[match[a]]];
    ++r->matches;
    *iou_sum += match_iou[a];
    if (h.has_last && h.last_track != e.track_id) ++r->id_switches;
    h.has_last = true;
    h.last_track = e.track_id;
    h.gt_boxes.push_back(g.box);
    h.est_boxes.push_back(e.box);
    (*previous)[g.track_id] = e.track_id;
  }
  for (size_t b = 0; b < ei.size(); ++b)
    if (std::find(match.begin(), match.end(), static_cast<int>(b)) == match.end()) ++r->false_positives;
}

// IDF1's global matching: IDTP of every (GT id, track id) pair, then the assignment maximising it.
void TrackingIdentityScores(const std::vector<io::TrackedBox>& est, const std::vector<io::TrackedBox>& gt,
                            const TrackingFrames& f, const TrackingOptions& o, TrackingResult* r) {
  std::map<int64_t, size_t> gt_index, est_index;
  for (size_t i = 0; i < f.stamps.size(); ++i) {
    for (size_t k : f.gt[i]) gt_index.emplace(gt[k].track_id, 0);
    for (size_t k : f.est[i]) est_index.emplace(est[k].track_id, 0);
  }
  size_t n = 0;
  for (auto& [id, idx] : gt_index) idx = n++;
  n = 0;
  for (auto& [id, idx] : est_index) idx = n++;
  r->gt_ids = static_cast<int64_t>(gt_index.size());
  r->track_ids = static_cast<int64_t>(est_index.size());
  std::vector<std::vector<double>> idtp(gt_index.size(), std::vector<double>(est_index.size(), 0));
  for (size_t i = 0; i < f.stamps.size(); ++i)
    for (size_t a : f.gt[i])
      for (size_t b : f.est[i]) {
        double iou = 0;
        if (TrackingPairAllowed(gt[a], est[b], o, &iou)) idtp[gt_index[gt[a].track_id]][est_index[est[b].track_id]] += 1;
      }
  std::vector<std::vector<double>> cost = idtp;
  for (auto& row : cost)
    for (double& c : row) c = -c;
  const std::vector<std::vector<bool>> all(cost.size(), std::vector<bool>(est_index.size(), true));
  const std::vector<int> assigned = MinCostAssignment(cost, all);
  double tp = 0;
  for (size_t g = 0; g < assigned.size(); ++g)
    if (assigned[g] >= 0) tp += idtp[g][assigned[g]];
  r->idtp = static_cast<int64_t>(std::llround(tp));
  r->idfn = r->gt_boxes - r->idtp;
  r->idfp = r->est_boxes - r->idtp;
  const int64_t denominator = r->gt_boxes + r->est_boxes;
  r->idf1 = denominator > 0 ? 2.0 * static_cast<double>(r->idtp) / static_cast<double>(denominator) : 0.0;
  r->idp = r->est_boxes > 0 ? static_cast<double>(r->idtp) / static_cast<double>(r->est_boxes) : 0.0;
  r->idr = r->gt_boxes > 0 ? static_cast<double>(r->idtp) / static_cast<double>(r->gt_boxes) : 0.0;
}

// sqrt(mean |v - mean v|^2) of a list of vectors.
double TrackingSpread(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double sum = 0;
  for (const Eigen::Vector3d& x : v) sum += (x - mean).squaredNorm();
  return std::sqrt(sum / static_cast<double>(v.size()));
}

// Fragmentations (per GT id: runs of matched frames - 1) and the static objects' jitter.
void TrackingHistoryScores(const std::map<int64_t, TrackingGtHistory>& history, const TrackingOptions& o,
                           TrackingResult* r) {
  double sum_center = 0, sum_size = 0;
  for (const auto& [id, h] : history) {
    int64_t runs = 0;
    for (size_t k = 0; k < h.matched.size(); ++k)
      if (h.matched[k] && (k == 0 || !h.matched[k - 1])) ++runs;
    if (runs > 1) r->fragmentations += runs - 1;
    if (h.est_boxes.size() < 2) continue;
    bool is_static = true;
    for (const OrientedBox3& g : h.gt_boxes)
      if ((g.center - h.gt_boxes.front().center).norm() > o.static_motion_m) is_static = false;
    if (!is_static) continue;
    std::vector<Eigen::Vector3d> centers, sizes;
    for (const OrientedBox3& e : h.est_boxes) centers.push_back(e.center), sizes.push_back(e.size);
    sum_center += TrackingSpread(centers);
    sum_size += TrackingSpread(sizes);
    ++r->jitter_objects;
  }
  if (r->jitter_objects > 0) {
    r->jitter_center_m = sum_center / static_cast<double>(r->jitter_objects);
    r->jitter_size_m = sum_size / static_cast<double>(r->jitter_objects);
  }
}

}  // namespace

Status TrackingOptions::Check() const {
  if (!(std::isfinite(iou_threshold) && iou_threshold > 0 && iou_threshold <= 1))
    return InvalidArgument("--mot_iou must be in (0, 1]");
  if (!(std::isfinite(max_time_diff_s) && max_time_diff_s >= 0)) return InvalidArgument("--max_time_diff_s must be >= 0");
  if (!(std::isfinite(static_motion_m) && static_motion_m >= 0)) return InvalidArgument("--static_motion_m must be >= 0");
  return Status::Ok();
}

Expected<TrackingResult> EvaluateTracking(const std::vector<io::TrackedBox>& estimate,
                                          const std::vector<io::TrackedBox>& truth, const TrackingOptions& o) {
  SEMSLAM_RETURN_IF_ERROR(o.Check());
  SEMSLAM_RETURN_IF_ERROR(TrackingCheckBoxes(truth, "ground-truth tracks"));
  SEMSLAM_RETURN_IF_ERROR(TrackingCheckBoxes(estimate, "tracks"));
  SEMSLAM_ASSIGN_OR_RETURN(const TrackingFrames f, GroupTrackingFrames(estimate, truth, o.max_time_diff_s));
  TrackingResult r;
  r.frames = static_cast<int64_t>(f.stamps.size());
  r.gt_boxes = static_cast<int64_t>(truth.size());
  r.est_boxes = static_cast<int64_t>(estimate.size()) - f.unmatched_stamp;
  r.est_boxes_unmatched_stamp = f.unmatched_stamp;
  std::map<int64_t, int64_t> previous;
  std::map<int64_t, TrackingGtHistory> history;
  double iou_sum = 0;
  for (size_t i = 0; i < f.stamps.size(); ++i)
    TrackingMatchFrame(estimate, truth, f.gt[i], f.est[i], o, &previous, &history, &r, &iou_sum);
  if (r.gt_boxes > 0)
    r.mota = 1.0 - static_cast<double>(r.false_negatives + r.false_positives + r.id_switches) /
                       static_cast<double>(r.gt_boxes);
  else
    r.mota = r.est_boxes == 0 ? 1.0 : 0.0;
  r.motp_iou = r.matches > 0 ? iou_sum / static_cast<double>(r.matches) : 0.0;
  TrackingIdentityScores(estimate, truth, f, o, &r);
  TrackingHistoryScores(history, o, &r);
  return r;
}

}  // namespace semslam::eval
