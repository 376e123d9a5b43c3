// Sliding window of keyframes optimized in Ceres: reprojection residuals (Huber) for every
// keyframe observation, depth residuals for observations with measured depth (weighted by the
// depth noise model), and the prior left by marginalizing older keyframes. The oldest keyframe
// is marginalized by Schur complement (with the landmarks it observes, VINS-Mono style), not
// dropped. Landmarks are world points created from depth.
//
// Visual-inertial mode (EnableImu): every keyframe with a speed-bias state (SetSpeedBias) has a
// parameter block [v_world (3), b_g (3), b_a (3)] of the IMU, and the IMU factor (AddImuFactor:
// the preintegration between consecutive keyframes) joins the same Ceres problem as the
// reprojection and depth residuals. Marginalization linearizes the IMU factor of the oldest
// keyframe through the same cost function, so the prior keeps its information on the next
// keyframe's pose and speed-bias block.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"
#include "semslam/vio/feature_depth.h"
#include "semslam/vio/imu_preintegration.h"

namespace semslam::vio {

struct SlidingWindowOptions {
  int window_size = 15;               // keyframes kept; the oldest is marginalized beyond this
  double reprojection_sigma_px = 1.0;
  double huber_sigmas = 2.0;          // robust loss threshold on whitened residuals (reprojection and depth)
  bool use_depth_residuals = true;
  DepthNoiseModel depth_noise;
  int max_iterations = 15;            // Ceres iterations per keyframe
  bool marginalize = true;            // false: the oldest keyframe is dropped (ablation)
  double outlier_threshold_px = 5.0;  // after optimization, observations beyond this are removed
  Status Check() const;
};

struct Observation {
  uint64_t keyframe_id = 0;
  Eigen::Vector2d xy;   // undistorted normalized coordinates
  double depth_m = 0;   // 0 = no depth
};

struct Landmark {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  std::vector<Observation> observations;  // in the window's keyframes only
  bool tracked = true;                     // the front-end still follows this feature
};

struct WindowStats {
  int keyframes = 0;
  int landmarks = 0;
  int residuals = 0;
  int removed_outliers = 0;
  int ceres_iterations = 0;
  double initial_cost = 0, final_cost = 0;
  bool marginalized = false;
};

class SlidingWindow {
 public:
  SlidingWindow(const SlidingWindowOptions& options, double focal_px);
  ~SlidingWindow();
  SlidingWindow(const SlidingWindow&) = delete;
  SlidingWindow& operator=(const SlidingWindow&) = delete;

  // Adds a keyframe with its observations of existing landmarks (ids not in the map are ignored).
  // The first keyframe after construction / Reset holds the gauge (kept constant until marginalized).
  // Keyframe ids increase (SEMSLAM_CHECK).
  void AddKeyframe(uint64_t keyframe_id, const Rigid3d& world_from_cam, const std::vector<std::pair<uint64_t, Observation>>& observations);
  // New landmark observed by the newest keyframe (its observation is added with it); needs a
  // keyframe (SEMSLAM_CHECK).
  void AddLandmark(uint64_t landmark_id, const Eigen::Vector3d& p_world, const Observation& observation);

  // Optimizes the window; then marginalizes (or drops) the oldest keyframe when over size.
  WindowStats Optimize();

  // Clears keyframes, landmarks, the prior and the IMU states and factors (not EnableImu).
  void Reset();

  // Visual-inertial mode from now on: gravity in the window's world frame and the camera-IMU
  // extrinsic (maps camera points into the IMU frame).
  void EnableImu(const Eigen::Vector3d& gravity_world, const Rigid3d& imu_from_cam);
  // Back to visual only (the IMU states and factors are dropped; the prior is kept only when it has
  // no speed-bias block, else it is dropped too and the oldest keyframe holds the gauge).
  void DisableImu();
  bool imu_enabled() const { return imu_enabled_; }
  const Eigen::Vector3d& gravity_world() const { return gravity_; }
  const Rigid3d& imu_from_cam() const { return imu_from_cam_; }
  // The speed-bias state of a window keyframe (SEMSLAM_CHECK: in the window, IMU enabled).
  void SetSpeedBias(uint64_t keyframe_id, const Eigen::Vector3d& velocity_world, const ImuBias& bias);
  // The IMU factor between window keyframes from_id < to_id (at most one per from_id; both need a
  // speed-bias state before Optimize uses it). Re-integrated when the bias estimate of from_id
  // moves beyond the preintegration's thresholds (ImuPreintegration::UpdateBias).
  void AddImuFactor(uint64_t from_id, uint64_t to_id, ImuPreintegration preintegration);
  // The inertial state of a window keyframe with a speed-bias state (nullopt otherwise).
  std::optional<ImuState> KeyframeImuState(uint64_t keyframe_id) const;
  int num_imu_factors() const { return static_cast<int>(imu_factors_.size()); }

  bool HasKeyframe(uint64_t id) const { return poses_.count(id) > 0; }
  const std::map<uint64_t, Rigid3d>& keyframe_poses() const { return poses_; }
  const std::map<uint64_t, Landmark>& landmarks() const { return landmarks_; }
  // Landmarks with a position (kept while the front-end still tracks them, even after their
  // keyframes left the window).
  const Landmark* FindLandmark(uint64_t id) const;
  // Drops landmarks (features lost by the front-end) that no window keyframe observes.
  void ForgetLandmarks(const std::vector<uint64_t>& ids);
  bool has_prior() const;
  // Keyframes marginalized so far, with their final estimate (oldest first).
  const std::vector<std::pair<uint64_t, Rigid3d>>& retired_keyframes() const { return retired_; }

  struct Prior;  // linear prior left by marginalization (defined in the .cc)
  struct Graph;  // parameter blocks and the list of residual blocks (defined in the .cc)

 private:
  void AddParameterBlocks(Graph* graph) const;
  // The window's factors, listed once: the same list builds the Ceres problem and is linearized
  // for marginalization. Returns the number of measurement residuals (the prior not counted).
  int AddFactors(Graph* graph) const;
  void Solve(Graph* graph, WindowStats* stats);
  void RemoveOutliers(const Graph& graph, WindowStats* stats);
  void MarginalizeOldest(Graph* graph);
  void DropOldest();
  void RemoveObservationsOf(uint64_t keyframe_id);

  SlidingWindowOptions options_;
  double focal_px_;
  std::map<uint64_t, Rigid3d> poses_;  // keyframe id (increasing) -> world_from_cam
  std::map<uint64_t, Landmark> landmarks_;
  uint64_t gauge_keyframe_ = 0;
  bool gauge_fixed_ = false;
  std::unique_ptr<Prior> prior_;
  std::vector<std::pair<uint64_t, Rigid3d>> retired_;
  bool imu_enabled_ = false;
  Eigen::Vector3d gravity_ = Eigen::Vector3d::Zero();
  Rigid3d imu_from_cam_;
  std::map<uint64_t, Eigen::Matrix<double, 9, 1>> speed_bias_;  // keyframe id -> [v, b_g, b_a]
  struct ImuFactor {
    uint64_t to = 0;
    ImuPreintegration preintegration;
  };
  std::map<uint64_t, ImuFactor> imu_factors_;  // from keyframe id -> factor
};

}  // namespace semslam::vio
