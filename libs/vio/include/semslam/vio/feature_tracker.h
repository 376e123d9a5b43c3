// Visual front-end: corners (FAST, Shi-Tomasi or ORB keypoints) spread by a minimum-distance
// mask, tracked frame to frame by pyramidal KLT with a forward-backward check. New corners are
// detected only where features are missing, to keep `max_features` alive (VINS-Mono scheme,
// with FAST as in CDSFusion). Coordinates are undistorted through the core Camera model.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/status.h"

namespace semslam::vio {

enum class DetectorType { kFast, kShiTomasi, kOrb };
const char* DetectorTypeName(DetectorType type);
Expected<DetectorType> ParseDetectorType(const std::string& name);  // "fast", "shi_tomasi", "orb"

struct FeatureTrackerOptions {
  DetectorType detector = DetectorType::kFast;
  int max_features = 300;    // target number of live features per frame
  int min_distance_px = 15;  // minimum distance between features (mask radius)
  int fast_threshold = 20;   // FAST intensity threshold; lowered to fast_min_threshold when too few corners
  int fast_min_threshold = 7;
  // Highly textured scenes: when FAST finds more than fast_surplus_factor * max_features corners,
  // the next frame starts from a threshold raised by 5 (up to fast_max_threshold); it falls back
  // towards fast_threshold when fewer are found. Less corner scoring and sorting for the same
  // strongest corners. fast_surplus_factor <= 0 keeps fast_threshold on every frame.
  double fast_surplus_factor = 4.0;
  int fast_max_threshold = 50;
  // New corners are detected only in frames where fewer than detect_below_fraction * max_features
  // features are alive (1 = in every frame where one is missing, the VINS-Mono scheme): frames that
  // lost only a few features skip detection.
  double detect_below_fraction = 0.9;
  double shi_tomasi_quality = 0.01;  // goodFeaturesToTrack quality level
  int klt_window_px = 21;            // KLT window side
  int klt_pyramid_levels = 3;        // pyramid levels above the base image
  int klt_max_iterations = 30;
  // Initial KLT guess: each feature's displacement in the previous frame (constant image
  // velocity); features without one take the median displacement of the others. Off = zero flow.
  bool klt_predict_flow = true;
  // With klt_predict_flow: pyramid levels of a first KLT pass for features with a velocity of
  // their own, from their predicted positions; features failing it (KLT status or forward-backward
  // check) are tracked again from zero flow with klt_pyramid_levels, as are new features.
  // -1 (or >= klt_pyramid_levels) = one pass with klt_pyramid_levels for all.
  int klt_predicted_levels = 1;
  double fb_max_error_px = 0.5;  // forward-backward check threshold; <= 0 disables the check
  // Pyramid levels of the backward KLT pass. It starts at the feature's previous position (the
  // answer of a consistent track), so it needs no coarse levels to find it; 0 = base image only.
  int fb_pyramid_levels = 0;
  int border_px = 3;  // features closer to the border are dropped
  // Rotation prior (fast rotation, motion blur): the whole-image rotation between consecutive
  // frames is estimated on small blurry images of about rotation_prior_width_px columns (Klein &
  // Murray 2008, PTAM's SmallBlurryImage; started from the last frame's rotation and from none).
  // KLT start positions are then the constant-velocity ones (klt_predict_flow) corrected by the
  // change of that rotation (its homography K dR K^-1), new features and the features the first
  // pass misses start from the rotation's homography instead of the median / zero flow, and the
  // odometry uses it as the rotation of its motion guess and to carry the rotation through lost
  // frames. false = the tracker without it.
  bool rotation_prior = false;  // off by default: no gain measured yet (docs/tools/vio_run.md, "Fast rotation")
  int rotation_prior_width_px = 80;
  Status Check() const;
};

struct Feature {
  uint64_t id = 0;
  Eigen::Vector2d uv;                                 // pixel in the (distorted) input image
  Eigen::Vector2d xy;                                 // undistorted normalized coordinates (x/z, y/z)
  int track_length = 1;                               // frames this feature has been seen, this one included
  Eigen::Vector2d flow_px = Eigen::Vector2d::Zero();  // uv displacement since the previous frame (0 if new)
};

struct TrackStats {
  int tracked = 0;        // features carried over from the previous frame
  int lost_klt = 0;       // dropped by KLT status / border / forward-backward check
  int masked = 0;         // dropped because they landed on masked pixels
  int detected = 0;       // new corners added in this frame
  int klt_retracked = 0;  // features the predicted KLT pass missed, tracked again through the full pyramid
  bool rotation_prior = false;    // the rotation prior of this frame was estimated (rotation_prior option)
  double rotation_prior_deg = 0;  // its angle
  // Wall time of the stages of this Track() call (ms).
  double pyramid_ms = 0, klt_ms = 0, mask_ms = 0, detect_ms = 0, rotation_prior_ms = 0;
};

class FeatureTracker {
 public:
  FeatureTracker(const FeatureTrackerOptions& options, const Camera& camera);
  ~FeatureTracker();
  FeatureTracker(const FeatureTracker&) = delete;
  FeatureTracker& operator=(const FeatureTracker&) = delete;

  // Tracks the previous features into `gray`, then detects new ones where features are missing.
  // `mask` (optional, same size, non-zero = usable) excludes pixels, e.g. dynamic objects.
  const std::vector<Feature>& Track(const GrayImage& gray, const GrayImage* mask = nullptr);
  // Removes features (outliers found by the pose estimator) from the current set.
  void Remove(const std::vector<uint64_t>& ids);
  // Forgets all features (tracking reset); ids keep increasing.
  void Reset();

  const std::vector<Feature>& features() const { return features_; }
  const TrackStats& last_stats() const { return stats_; }
  const Camera& camera() const { return camera_; }
  // The rotation prior of the last Track (cur_from_prev in camera axes, pinhole), nullopt when it
  // is off or was not estimated (first frame, alignment rejected).
  std::optional<Eigen::Matrix3d> last_rotation() const;

 private:
  struct Impl;
  // The phases of Track, in order (the frame's images live in Impl).
  void BuildPyramid(const GrayImage& gray, const GrayImage* mask);
  void EstimateRotation();
  void TrackFeatures();
  void UpdateMedianFlow();
  void SpreadFeatures();
  void DetectFeatures();

  FeatureTrackerOptions options_;
  Camera camera_;
  std::vector<Feature> features_;
  TrackStats stats_;
  uint64_t next_id_ = 1;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semslam::vio
