#include "semslam/objects/tracker.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>
#include <fmt/format.h>

#include "semslam/objects/association.h"
#include "semslam/objects/box_fit.h"

namespace semslam::objects {
namespace {

constexpr double kTrackerForbidden = 1e9;
using TrackerVec7 = Eigen::Matrix<double, 7, 1>;

// The measurement [x y z yaw l w h] of a box, its yaw (and l, w) turned by a quarter when that
// brings it closer to the track's yaw (boxes are symmetric under half turns; near-square boxes
// swap sides), the yaw within a quarter turn of the track's.
TrackerVec7 TrackerMeasurement(const OrientedBox3& z, double track_yaw) {
  double yaw = z.yaw, l = z.size.x(), w = z.size.y();
  double d = WrapHalfTurn(yaw - track_yaw);
  const double d2 = WrapHalfTurn(yaw + M_PI / 2 - track_yaw);
  if (std::abs(d2) < std::abs(d)) {
    d = d2;
    std::swap(l, w);
  }
  TrackerVec7 m;
  m << z.center, track_yaw + d, l, w, z.size.z();
  return m;
}

}  // namespace

Status TrackerOptions::Check() const {
  if (!(min_iou > 0 && min_iou <= 1)) return InvalidArgument(fmt::format("tracker min_iou must be in (0, 1], got {}", min_iou));
  if (!(max_center_distance_m >= 0)) return InvalidArgument("tracker max_center_distance_m must be >= 0");
  if (birth_hits < 1) return InvalidArgument("tracker birth_hits must be >= 1");
  if (death_misses < 1) return InvalidArgument("tracker death_misses must be >= 1");
  for (double s : {accel_sigma, size_sigma, yaw_sigma, measurement_center_sigma, measurement_size_sigma,
                   measurement_yaw_sigma})
    if (!(s > 0)) return InvalidArgument("tracker noise sigmas must be > 0");
  return Status::Ok();
}

OrientedBox3 Track::Box() const {
  OrientedBox3 b;
  b.center = x.head<3>();
  b.yaw = WrapHalfTurn(x(3));
  b.size = x.segment<3>(4).cwiseMax(0.0);
  return b;
}

BoxTracker::BoxTracker(TrackerOptions options) : options_(std::move(options)) {}

void BoxTracker::Predict(Track* t, double dt) const {
  dt = std::max(dt, 1e-3);
  Eigen::Matrix<double, 10, 10> F = Eigen::Matrix<double, 10, 10>::Identity();
  Eigen::Matrix<double, 10, 10> Q = Eigen::Matrix<double, 10, 10>::Zero();
  const double qa = options_.accel_sigma * options_.accel_sigma;
  for (int k = 0; k < 3; ++k) {
    F(k, 7 + k) = dt;
    Q(k, k) = qa * dt * dt * dt * dt / 4;
    Q(k, 7 + k) = Q(7 + k, k) = qa * dt * dt * dt / 2;
    Q(7 + k, 7 + k) = qa * dt * dt;
    Q(4 + k, 4 + k) = options_.size_sigma * options_.size_sigma * dt;
  }
  Q(3, 3) = options_.yaw_sigma * options_.yaw_sigma * dt;
  t->x = F * t->x;
  t->P = F * t->P * F.transpose() + Q;
}

void BoxTracker::Correct(Track* t, const OrientedBox3& box) const {
  const TrackerVec7 z = TrackerMeasurement(box, t->x(3));
  Eigen::Matrix<double, 7, 10> H = Eigen::Matrix<double, 7, 10>::Zero();
  H.leftCols<7>().setIdentity();
  Eigen::Matrix<double, 7, 7> R = Eigen::Matrix<double, 7, 7>::Zero();
  const double c2 = options_.measurement_center_sigma * options_.measurement_center_sigma;
  const double s2 = options_.measurement_size_sigma * options_.measurement_size_sigma;
  R.diagonal() << c2, c2, c2, options_.measurement_yaw_sigma * options_.measurement_yaw_sigma, s2, s2, s2;
  const TrackerVec7 innovation = z - H * t->x;
  const Eigen::Matrix<double, 7, 7> S = H * t->P * H.transpose() + R;
  const Eigen::Matrix<double, 10, 7> K = t->P * H.transpose() * S.inverse();
  t->x += K * innovation;
  t->P = (Eigen::Matrix<double, 10, 10>::Identity() - K * H) * t->P;
  t->x(3) = WrapHalfTurn(t->x(3));
}

Track BoxTracker::Start(const TrackDetection& d) {
  Track t;
  t.id = next_id_++;
  t.x.setZero();
  t.x.head<3>() = d.box.center;
  t.x(3) = d.box.yaw;
  t.x.segment<3>(4) = d.box.size;
  t.P.setZero();
  const double c2 = options_.measurement_center_sigma * options_.measurement_center_sigma;
  const double s2 = options_.measurement_size_sigma * options_.measurement_size_sigma;
  t.P.diagonal() << c2, c2, c2, options_.measurement_yaw_sigma * options_.measurement_yaw_sigma, s2, s2, s2, 1, 1, 1;
  t.hits = 1;
  t.age = 1;
  t.label = d.label;
  t.object_id = d.object_id;
  t.updated = true;
  t.confirmed = options_.birth_hits <= 1;
  t.first_center = d.box.center;
  return t;
}

std::vector<int64_t> BoxTracker::Step(double dt_s, const std::vector<TrackDetection>& detections,
                                      const TrackInViewTest& in_view) {
  for (Track& t : tracks_) {
    Predict(&t, dt_s);
    t.updated = false;
    ++t.age;
  }
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(detections.size()),
                                                   static_cast<Eigen::Index>(tracks_.size()), kTrackerForbidden);
  for (size_t i = 0; i < detections.size(); ++i)
    for (size_t j = 0; j < tracks_.size(); ++j) {
      if (detections[i].label != tracks_[j].label) continue;
      const OrientedBox3 predicted = tracks_[j].Box();
      const double iou = BoxIoU(detections[i].box, predicted);
      const double dist = (detections[i].box.center - predicted.center).norm();
      double c = kTrackerForbidden;
      if (iou >= options_.min_iou) c = 1 - iou;
      else if (dist <= options_.max_center_distance_m) c = 1 + dist / std::max(options_.max_center_distance_m, 1e-9);
      cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = c;
    }
  const std::vector<int> match = SolveAssignment(cost, kTrackerForbidden);
  std::vector<int64_t> ids(detections.size(), 0);
  std::vector<Track> started;
  for (size_t i = 0; i < detections.size(); ++i) {
    if (match[i] < 0) {
      started.push_back(Start(detections[i]));
      ids[i] = started.back().id;
      continue;
    }
    Track& t = tracks_[match[i]];
    Correct(&t, detections[i].box);
    t.updated = true;
    ++t.hits;
    t.misses = 0;
    if (detections[i].object_id != 0) t.object_id = detections[i].object_id;
    if (!t.confirmed && t.hits >= options_.birth_hits) {
      t.confirmed = true;
      t.first_center = t.x.head<3>();
    }
    if (t.confirmed) t.max_displacement_m = std::max(t.max_displacement_m, (t.x.head<3>() - t.first_center).norm());
    ids[i] = t.id;
  }
  std::vector<Track> alive;
  for (Track& t : tracks_) {
    if (!t.updated && !t.confirmed) continue;  // a tentative track needs consecutive hits
    if (!t.updated && in_view && in_view(t.Box())) ++t.misses;
    if (t.misses >= options_.death_misses) {
      if (t.confirmed) finished_.push_back(t);
      continue;
    }
    alive.push_back(std::move(t));
  }
  tracks_ = std::move(alive);
  for (Track& t : started) tracks_.push_back(std::move(t));
  return ids;
}

}  // namespace semslam::objects
