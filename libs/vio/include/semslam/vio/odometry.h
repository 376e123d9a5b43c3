// RGB-D (visual-inertial when SetImu is given samples) odometry: front-end (FeatureTracker) +
// feature depth + metric initialization from depth + keyframe selection (VINS criteria) +
// sliding-window back-end + PnP tracking of every frame, with tracking-loss detection and
// re-initialization from depth.
//
// With an IMU: visual odometry runs until the depth-aided initialization (imu_initialization.h)
// over the window's keyframes passes its checks; then the window switches to VIO in place (the
// same world frame and poses; gravity estimated in it): per-keyframe speed-bias states and IMU
// factors between consecutive keyframes. Every frame's PnP starts from the IMU prediction from the
// last keyframe; when vision fails (PnP rejected) the frame is posed by the IMU alone (INERTIAL)
// for at most imu.max_inertial_s, and a frame with enough depth features becomes a keyframe linked
// to the window by its IMU factor alone, so tracking continues in the same frame.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"
#include "semslam/vio/feature_depth.h"
#include "semslam/vio/feature_tracker.h"
#include "semslam/vio/imu_initialization.h"
#include "semslam/vio/imu_preintegration.h"
#include "semslam/vio/loop_closure.h"
#include "semslam/vio/pose_estimator.h"
#include "semslam/vio/sliding_window.h"

namespace semslam::vio {

struct KeyframeOptions {
  double min_parallax_px = 10.0;     // mean feature parallax since the last keyframe (VINS: 10 px at f=460)
  double parallax_focal_px = 460.0;  // parallax is measured in pixels of this virtual focal length
  int min_tracked_landmarks = 50;    // fewer landmarks tracked: new keyframe
  int max_interval_frames = 10;      // at most this many frames between keyframes
  // The parallax criterion fires only this many frames after the last keyframe (the tracked-count
  // and interval criteria always fire). A fast camera exceeds min_parallax_px in every frame, and
  // every keyframe costs a back-end optimization; N > 1 makes at most one parallax keyframe every
  // N frames. 1 = VINS criteria unchanged (default; the trade-off is measured in
  // docs/tools/vio_run.md).
  int min_parallax_interval_frames = 1;
  // Parallax after removing the tracked rotation since the keyframe (translation-induced only).
  bool compensate_rotation = false;
  Status Check() const;
};

struct OdometryImuOptions {
  ImuPreintegrationOptions preintegration;  // noise densities (RunVio: the dataset's when it has them)
  ImuInitializationOptions initialization;
  int init_min_keyframes = 8;               // window keyframes before an initialization attempt
  // The initialization's keyframes: the window's, plus the keyframes marginalized before it (their
  // last optimized poses) back to init_max_duration_s before the newest, at least
  // init_min_interval_s apart; an attempt needs init_min_duration_s of them (a fast-moving window
  // spans a fraction of a second, too short to tell a gyroscope bias or gravity from noise).
  double init_min_duration_s = 1.0;
  double init_max_duration_s = 2.0;
  double init_min_interval_s = 0.1;
  double max_inertial_s = 2.0;              // vision failure longer than this: tracking is lost
  Status Check() const;
};

// Frame-to-keyframe fallback before a re-initialization (issue 16). When PnP against the tracked
// landmarks fails (frame-to-frame KLT broke: a fast turn, dropped frames) and no IMU carries the
// frame, the frame's ORB features are matched against those of the last `keyframes` keyframes,
// newest first (their grey and depth images are kept; ORB is extracted only when the fallback
// runs), with loop closure's verification (MatchLoopFeatures: PnP RANSAC on the keyframe's
// depth-backed points, the frame's own depth agreeing, 3D-3D refinement) and `min_inliers`
// inliers. When one passes, the frame becomes a keyframe at that pose (state RECOVERED): the
// window's landmarks it still tracks within pose.inlier_threshold_px are kept as its
// observations, its other features with depth become new landmarks, and tracking continues in
// the same world frame and window instead of re-initializing. Frames where PnP succeeds are
// untouched by it.
struct KeyframeFallbackOptions {
  bool enabled = true;
  int keyframes = 2;     // last keyframes tried
  int min_inliers = 20;  // PnP inliers (above pose.min_inliers' 12; loop closure asks 30 of far views)
  // Descriptor ratio test. Looser than loop closure's 0.8: the candidate is a known recent
  // keyframe, not a database retrieval, and the geometric checks guard the pose (ORB-SLAM's
  // frame-to-frame matching uses 0.9 too). On the reproduced loss (docs/tools/vio_run.md) 0.8 left
  // 28 matches and 20 PnP inliers, 0.9 52 and 29.
  double match_ratio = 0.9;
  OrbExtractionOptions orb;  // the loop-closure extraction's defaults
  Status Check() const;
};

struct OdometryOptions {
  FeatureTrackerOptions tracker;
  FeatureDepthOptions depth;
  PoseEstimatorOptions pose;
  SlidingWindowOptions window;
  KeyframeOptions keyframe;
  OdometryImuOptions imu;      // used after SetImu only
  KeyframeFallbackOptions keyframe_fallback;
  int min_init_features = 30;  // features with valid depth needed to (re-)initialize
  uint64_t seed = 1;           // RANSAC seed (frame index is mixed in)
  Status Check() const;
};

// kInertial: posed by IMU propagation alone (vision failed; VIO only). kRecovered: PnP failed and
// the keyframe fallback posed the frame (KeyframeFallbackOptions); tracked, no re-initialization.
enum class TrackingState { kNotInitialized, kTracking, kLost, kReinitialized, kInertial, kRecovered };
const char* TrackingStateName(TrackingState state);

struct FrameResult {
  size_t index = 0;
  int64_t t_ns = 0;
  TrackingState state = TrackingState::kNotInitialized;
  Rigid3d world_from_cam;  // estimate at the time of tracking
  bool is_keyframe = false;
  int num_features = 0;  // live features after tracking and detection
  int num_tracked = 0;   // carried over from the previous frame
  int num_detected = 0;
  int num_with_depth = 0;
  int num_landmarks_tracked = 0;  // features with a landmark (used for PnP)
  int num_inliers = 0;
  double frontend_ms = 0;  // detection + tracking + depth lookup
  double tracking_ms = 0;  // PnP + refinement
  double backend_ms = 0;   // window optimization + marginalization (keyframes only)
};

// The visual-inertial initialization as it happened (RunVio's run.json).
struct ImuInitializationInfo {
  bool enabled = false;      // SetImu was called
  bool initialized = false;  // the window switched to VIO
  int attempts = 0;
  size_t frame_index = 0;    // frame of the keyframe at which it passed
  int64_t t_ns = 0;
  std::string last_failure;  // reason of the last failed attempt
  ImuInitializationResult result;  // of the successful attempt (or the last one)
};

class RgbdOdometry {
 public:
  RgbdOdometry(const OdometryOptions& options, const Camera& camera);
  ~RgbdOdometry();
  RgbdOdometry(const RgbdOdometry&) = delete;
  RgbdOdometry& operator=(const RgbdOdometry&) = delete;

  // Processes the next frame. `depth` is registered to `gray` (may be empty: no depth); `mask`
  // (optional, non-zero = usable) excludes pixels such as dynamic objects.
  FrameResult Process(size_t index, int64_t t_ns, const GrayImage& gray, const DepthImage& depth,
                      const GrayImage* mask = nullptr);

  // Visual-inertial mode: IMU samples sorted by stamp in camera time (t_imu - time offset), the
  // camera-IMU extrinsic (maps camera points into the IMU frame). Before the first Process.
  void SetImu(ImuSamples samples, const Rigid3d& imu_from_cam);
  const ImuInitializationInfo& imu_initialization() const;

  // Poses of every processed frame with the latest keyframe estimates: a non-keyframe is
  // expressed relative to the keyframe it was tracked from, so back-end corrections carry over.
  std::vector<Rigid3d> FinalPoses() const;
  // Keyframe indices (frame indices) in order.
  std::vector<size_t> KeyframeIndices() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semslam::vio
