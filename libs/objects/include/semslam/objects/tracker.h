// 3D multi-object tracking of boxes (issue 19 item 4, AB3DMOT): one Kalman filter per track over
// [x, y, z, yaw, l, w, h, vx, vy, vz] with constant velocity; detections are associated with the
// tracks' predicted boxes by 3D IoU (core BoxIoU), with the centre distance as a fallback for boxes
// that do not overlap, by the Hungarian method; a track is confirmed after birth_hits hits and
// dies after death_misses frames in view without a detection.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/box3.h"
#include "semslam/core/status.h"

namespace semslam::objects {

struct TrackerOptions {
  double min_iou = 0.05;                  // 3D IoU at or above which a detection may match
  double max_center_distance_m = 0.3;     // fallback: centres this close match without overlap
  int birth_hits = 2;                     // hits (including the first) before a track is reported
  int death_misses = 5;                   // consecutive in-view frames without a detection
  // Noise (standard deviations): acceleration (m/s^2) and size / yaw random walk (per sqrt(s)) of
  // the motion model; measurement noise of centre, size (m) and yaw (rad).
  double accel_sigma = 0.5;
  double size_sigma = 0.02;
  double yaw_sigma = 0.05;
  double measurement_center_sigma = 0.05;
  double measurement_size_sigma = 0.08;
  double measurement_yaw_sigma = 0.15;
  Status Check() const;
};

struct TrackDetection {
  OrientedBox3 box;
  int label = 0;
  int64_t object_id = 0;  // the map object the detection was associated with (0: none)
};

struct Track {
  int64_t id = 0;
  Eigen::Matrix<double, 10, 1> x;   // x y z yaw l w h vx vy vz
  Eigen::Matrix<double, 10, 10> P;
  int hits = 0, misses = 0, age = 0;
  int label = 0;
  int64_t object_id = 0;
  bool confirmed = false;
  bool updated = false;              // matched in the last Step
  Eigen::Vector3d first_center = Eigen::Vector3d::Zero();  // centre when confirmed
  double max_displacement_m = 0;     // of the filtered centre from first_center

  OrientedBox3 Box() const;
};

// Whether a track's predicted box is in view of the current frame (misses count only then).
using TrackInViewTest = std::function<bool(const OrientedBox3&)>;

class BoxTracker {
 public:
  explicit BoxTracker(TrackerOptions options);
  // Predicts every track dt_s ahead, associates the detections, updates, births and deaths.
  // Returns per detection the id of the track it updated or started.
  std::vector<int64_t> Step(double dt_s, const std::vector<TrackDetection>& detections, const TrackInViewTest& in_view);
  const std::vector<Track>& tracks() const { return tracks_; }
  // Tracks that died, kept for their displacement (dynamic flags).
  const std::vector<Track>& finished() const { return finished_; }

 private:
  void Predict(Track* t, double dt_s) const;
  void Correct(Track* t, const OrientedBox3& z) const;
  Track Start(const TrackDetection& d);

  TrackerOptions options_;
  int64_t next_id_ = 1;
  std::vector<Track> tracks_;
  std::vector<Track> finished_;
};

}  // namespace semslam::objects
