#include "semslam/vio/odometry.h"

#include <algorithm>
#include <deque>
#include <map>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "semslam/core/check.h"
#include "semslam/core/timer.h"

namespace semslam::vio {

Status KeyframeOptions::Check() const {
  if (!(min_parallax_px >= 0)) return InvalidArgument("keyframe.min_parallax_px must be >= 0");
  if (!(parallax_focal_px > 0)) return InvalidArgument("keyframe.parallax_focal_px must be > 0");
  if (min_tracked_landmarks < 0) return InvalidArgument("keyframe.min_tracked_landmarks must be >= 0");
  if (max_interval_frames < 1) return InvalidArgument("keyframe.max_interval_frames must be >= 1");
  if (min_parallax_interval_frames < 1)
    return InvalidArgument("keyframe.min_parallax_interval_frames must be >= 1");
  return Status::Ok();
}

Status OdometryImuOptions::Check() const {
  std::string error;
  if (!preintegration.IsValid(&error)) return InvalidArgument("imu.preintegration: " + error);
  if (!initialization.IsValid(&error)) return InvalidArgument("imu.initialization: " + error);
  if (init_min_keyframes < 3) return InvalidArgument("imu.init_min_keyframes must be >= 3");
  if (!(max_inertial_s >= 0)) return InvalidArgument("imu.max_inertial_s must be >= 0");
  if (!(init_min_duration_s >= 0) || !(init_max_duration_s >= init_min_duration_s) || !(init_min_interval_s >= 0))
    return InvalidArgument("imu.init_*_duration_s / init_min_interval_s must satisfy 0 <= min <= max, interval >= 0");
  return Status::Ok();
}

Status KeyframeFallbackOptions::Check() const {
  if (keyframes < 1) return InvalidArgument("keyframe_fallback.keyframes must be >= 1");
  if (min_inliers < 4) return InvalidArgument("keyframe_fallback.min_inliers must be >= 4");
  if (!(match_ratio > 0 && match_ratio <= 1)) return InvalidArgument("keyframe_fallback.match_ratio must be in (0, 1]");
  return orb.Check();
}

Status OdometryOptions::Check() const {
  SEMSLAM_RETURN_IF_ERROR(tracker.Check());
  SEMSLAM_RETURN_IF_ERROR(depth.Check());
  SEMSLAM_RETURN_IF_ERROR(pose.Check());
  SEMSLAM_RETURN_IF_ERROR(window.Check());
  SEMSLAM_RETURN_IF_ERROR(keyframe.Check());
  SEMSLAM_RETURN_IF_ERROR(imu.Check());
  SEMSLAM_RETURN_IF_ERROR(keyframe_fallback.Check());
  if (min_init_features < 4) return InvalidArgument("min_init_features must be >= 4");
  return Status::Ok();
}

const char* TrackingStateName(TrackingState state) {
  switch (state) {
    case TrackingState::kNotInitialized:
      return "NOT_INITIALIZED";
    case TrackingState::kTracking:
      return "TRACKING";
    case TrackingState::kLost:
      return "LOST";
    case TrackingState::kReinitialized:
      return "REINITIALIZED";
    case TrackingState::kInertial:
      return "INERTIAL";
    case TrackingState::kRecovered:
      return "RECOVERED";
  }
  return "?";
}

struct RgbdOdometry::Impl {
  struct FrameRecord {
    Rigid3d pose_at_tracking;
    std::optional<uint64_t> anchor;  // keyframe id the frame is expressed in
    Rigid3d kf_from_frame;
    bool is_keyframe = false;
  };

  OdometryOptions options;
  Camera camera;
  double focal;
  FeatureTracker tracker;
  SlidingWindow window;
  bool initialized = false;
  bool ever_initialized = false;
  Rigid3d last_pose, prev_pose;
  bool have_prev = false;
  uint64_t last_kf = 0;
  std::unordered_map<uint64_t, Eigen::Vector2d> kf_xy;  // feature positions at the last keyframe
  size_t frames_since_kf = 0;
  std::vector<FrameRecord> records;
  std::map<uint64_t, size_t> keyframes;  // keyframe id -> frame index
  // Visual-inertial mode (SetImu).
  bool has_imu = false;
  ImuSamples imu;
  Rigid3d imu_from_cam;
  ImuInitializationInfo imu_info;
  std::map<uint64_t, int64_t> kf_t;  // keyframe id -> stamp
  // Until VIO initializes: every keyframe's last optimized pose (marginalized ones keep theirs).
  std::map<uint64_t, Rigid3d> kf_pose_history;
  // Keyframe fallback: the last keyframes' images (newest last), ORB features extracted on demand.
  struct FallbackKeyframe {
    uint64_t id = 0;
    GrayImage gray, mask;
    DepthImage depth;
    std::optional<LoopFeatures> orb;
  };
  std::deque<FallbackKeyframe> fallback_kfs;
  // The images of the frame being processed (valid during Process).
  const GrayImage* frame_gray = nullptr;
  const DepthImage* frame_depth = nullptr;
  const GrayImage* frame_mask = nullptr;
  int64_t cur_t = 0;                 // stamp of the frame being processed
  std::optional<int64_t> inertial_since;  // first frame of the current vision failure

  Impl(const OdometryOptions& o, const Camera& c)
      : options(o),
        camera(c),
        focal(0.5 * (c.fx + c.fy)),
        tracker(o.tracker, c),
        window(o.window, 0.5 * (c.fx + c.fy)) {}

  bool Initialize(size_t index, const Rigid3d& pose, const std::vector<Feature>& features,
                  const std::vector<double>& depths) {
    int with_depth = 0;
    for (double d : depths) with_depth += d > 0 ? 1 : 0;
    if (with_depth < options.min_init_features) return false;
    window.Reset();
    window.DisableImu();  // VIO resumes after the next successful initialization
    kf_pose_history.clear();
    window.AddKeyframe(index, pose, {});
    kf_t[index] = cur_t;
    for (size_t i = 0; i < features.size(); ++i) {
      if (depths[i] <= 0) continue;
      const Eigen::Vector3d p_cam = depths[i] * Eigen::Vector3d(features[i].xy.x(), features[i].xy.y(), 1.0);
      Observation o;
      o.xy = features[i].xy;
      o.depth_m = depths[i];
      window.AddLandmark(features[i].id, pose * p_cam, o);
    }
    SetKeyframeReference(index, features);
    keyframes[index] = index;
    initialized = true;
    return true;
  }

  void SetKeyframeReference(uint64_t id, const std::vector<Feature>& features) {
    last_kf = id;
    kf_xy.clear();
    for (const Feature& f : features) kf_xy[f.id] = f.xy;
    frames_since_kf = 0;
  }

  // The last pose with the rotation since the last frame that the tracker's rotation prior measured
  // (lost frames and re-initializations: the camera keeps turning while vision fails); the last
  // pose itself without a prior.
  Rigid3d CarriedPose() const {
    Rigid3d pose = last_pose;
    if (const auto r = tracker.last_rotation(); r && ever_initialized && !records.empty())
      pose.rotation = (last_pose.rotation * Eigen::Quaterniond(Eigen::Matrix3d(r->transpose()))).normalized();
    return pose;
  }

  // The phases of Process, in order.
  void FrontEnd(const GrayImage& gray, const DepthImage& depth, const GrayImage* mask, FrameResult* res);
  FrameResult Finish(const Rigid3d& pose, FrameResult* res);
  void ForgetLostFeatures();
  PoseEstimate TrackPose(size_t index, FrameResult* res);
  void RemoveOutliers(const PoseEstimate& est);
  bool NeedKeyframe(const Rigid3d& pose, const PoseEstimate& est) const;
  void AddKeyframe(size_t index, const PoseEstimate& est, Rigid3d* pose);
  // IMU: the camera pose at t_ns predicted from the last keyframe's state (VIO active only).
  std::optional<Rigid3d> ImuPredict(int64_t t_ns) const;
  bool VioActive() const { return window.imu_enabled() && window.KeyframeImuState(last_kf).has_value(); }
  void LinkNewKeyframe(uint64_t id);
  void TryInitializeImu(size_t index);
  std::vector<uint64_t> ImuInitKeyframes() const;
  bool TrackInertial(size_t index, Rigid3d* pose, FrameResult* res);
  void KeepFallbackKeyframe(uint64_t id, const GrayImage& gray, const DepthImage& depth, const GrayImage* mask);
  bool TrackFromKeyframes(size_t index, const GrayImage& gray, const DepthImage& depth, const GrayImage* mask,
                          Rigid3d* pose, FrameResult* res);

  // The current frame (valid during Process).
  std::vector<Feature> features;
  std::vector<double> depths;                // per feature, 0 = none
  std::vector<Correspondence> corr;          // features with a landmark
  std::vector<size_t> corr_feature;          // corr index -> feature index
  std::unordered_set<uint64_t> outlier_set;  // PnP outliers (feature ids)
};

// Front-end: tracking, detection, depth per feature.
void RgbdOdometry::Impl::FrontEnd(const GrayImage& gray, const DepthImage& depth, const GrayImage* mask,
                                  FrameResult* res) {
  Stopwatch watch;
  features = tracker.Track(gray, mask);
  depths.assign(features.size(), 0.0);
  for (size_t i = 0; i < features.size(); ++i) {
    const auto d = SampleFeatureDepth(depth, features[i].uv, options.depth);
    if (d) {
      depths[i] = *d;
      ++res->num_with_depth;
    }
  }
  res->frontend_ms = watch.ElapsedMs();
  res->num_features = static_cast<int>(features.size());
  res->num_tracked = tracker.last_stats().tracked;
  res->num_detected = tracker.last_stats().detected;
}

// Records the frame (relative to the current keyframe when there is one) and returns its result.
FrameResult RgbdOdometry::Impl::Finish(const Rigid3d& pose, FrameResult* res) {
  FrameRecord rec;
  rec.pose_at_tracking = pose;
  if (initialized && window.HasKeyframe(last_kf)) {
    rec.anchor = last_kf;
    rec.kf_from_frame = window.keyframe_poses().at(last_kf).Inverse() * pose;
  }
  rec.is_keyframe = res->is_keyframe;
  records.push_back(rec);
  if (res->is_keyframe && initialized) KeepFallbackKeyframe(res->index, *frame_gray, *frame_depth, frame_mask);
  if (records.size() >= 2 || have_prev) {
    prev_pose = last_pose;
    have_prev = true;
  }
  last_pose = pose;
  res->world_from_cam = pose;
  return *res;
}

// Landmarks whose feature the front-end lost are no longer tracked.
void RgbdOdometry::Impl::ForgetLostFeatures() {
  std::unordered_set<uint64_t> alive;
  for (const Feature& f : features) alive.insert(f.id);
  std::vector<uint64_t> gone;
  for (const auto& [id, l] : window.landmarks())
    if (l.tracked && alive.count(id) == 0) gone.push_back(id);
  window.ForgetLandmarks(gone);
}

// Tracking: PnP (RANSAC with depth) against the window's landmarks.
PoseEstimate RgbdOdometry::Impl::TrackPose(size_t index, FrameResult* res) {
  Stopwatch watch;
  Rigid3d guess = last_pose;
  if (have_prev) guess = last_pose * (prev_pose.Inverse() * last_pose);
  if (const auto predicted = ImuPredict(cur_t)) guess = *predicted;
  corr.clear();
  corr_feature.clear();
  for (size_t i = 0; i < features.size(); ++i) {
    const Landmark* l = window.FindLandmark(features[i].id);
    if (l == nullptr) continue;
    Correspondence c;
    c.p_world = l->p_world;
    c.xy = features[i].xy;
    c.depth_m = depths[i];
    corr.push_back(c);
    corr_feature.push_back(i);
  }
  res->num_landmarks_tracked = static_cast<int>(corr.size());
  const uint64_t seed = options.seed * 0x9E3779B97F4A7C15ULL + index;
  const PoseEstimate est = EstimatePose(corr, guess, focal, seed, options.pose);
  res->tracking_ms = watch.ElapsedMs();
  res->num_inliers = est.num_inliers;
  return est;
}

// Outliers leave the front-end.
void RgbdOdometry::Impl::RemoveOutliers(const PoseEstimate& est) {
  std::vector<uint64_t> outliers;
  for (size_t k = 0; k < corr.size(); ++k)
    if (!est.inliers[k]) outliers.push_back(features[corr_feature[k]].id);
  tracker.Remove(outliers);
  window.ForgetLandmarks(outliers);
  outlier_set = std::unordered_set<uint64_t>(outliers.begin(), outliers.end());
}

// Keyframe decision (VINS: parallax since the last keyframe, tracked count) + max interval.
// With compensate_rotation the keyframe rays are first rotated into this frame by the tracked
// relative rotation (VINS does this with the gyro), so parallax measures translation only.
bool RgbdOdometry::Impl::NeedKeyframe(const Rigid3d& pose, const PoseEstimate& est) const {
  const KeyframeOptions& ko = options.keyframe;
  Eigen::Matrix3d cur_from_kf = Eigen::Matrix3d::Identity();
  if (ko.compensate_rotation && window.HasKeyframe(last_kf))
    cur_from_kf = (pose.rotation.conjugate() * window.keyframe_poses().at(last_kf).rotation).toRotationMatrix();
  double parallax_sum = 0;
  int parallax_n = 0;
  for (const Feature& f : features) {
    if (outlier_set.count(f.id)) continue;
    const auto it = kf_xy.find(f.id);
    if (it == kf_xy.end()) continue;
    Eigen::Vector2d xy_kf = it->second;
    if (ko.compensate_rotation) {
      const Eigen::Vector3d r = cur_from_kf * Eigen::Vector3d(xy_kf.x(), xy_kf.y(), 1.0);
      if (r.z() <= 1e-6) continue;
      xy_kf = r.head<2>() / r.z();
    }
    parallax_sum += (f.xy - xy_kf).norm() * ko.parallax_focal_px;
    ++parallax_n;
  }
  const double parallax = parallax_n > 0 ? parallax_sum / parallax_n : 1e9;
  const bool parallax_allowed = static_cast<int>(frames_since_kf) >= ko.min_parallax_interval_frames;
  return (parallax_allowed && parallax >= ko.min_parallax_px) || est.num_inliers < ko.min_tracked_landmarks ||
         static_cast<int>(frames_since_kf) >= ko.max_interval_frames;
}

// Keyframe: inlier observations of existing landmarks, new landmarks from depth, back-end.
void RgbdOdometry::Impl::AddKeyframe(size_t index, const PoseEstimate& est, Rigid3d* pose) {
  std::vector<std::pair<uint64_t, Observation>> obs;
  for (size_t k = 0; k < corr.size(); ++k) {
    if (!est.inliers[k]) continue;
    const size_t i = corr_feature[k];
    Observation o;
    o.xy = features[i].xy;
    o.depth_m = depths[i];
    obs.emplace_back(features[i].id, o);
  }
  window.AddKeyframe(index, *pose, obs);
  kf_t[index] = cur_t;
  LinkNewKeyframe(index);
  for (size_t i = 0; i < features.size(); ++i) {
    if (depths[i] <= 0 || outlier_set.count(features[i].id) || window.FindLandmark(features[i].id) != nullptr)
      continue;
    const Eigen::Vector3d p_cam = depths[i] * Eigen::Vector3d(features[i].xy.x(), features[i].xy.y(), 1.0);
    Observation o;
    o.xy = features[i].xy;
    o.depth_m = depths[i];
    window.AddLandmark(features[i].id, *pose * p_cam, o);
  }
  window.Optimize();
  if (window.HasKeyframe(index)) *pose = window.keyframe_poses().at(index);
  keyframes[index] = index;
  SetKeyframeReference(index, tracker.features());
  if (has_imu && !window.imu_enabled()) TryInitializeImu(index);
}

std::optional<Rigid3d> RgbdOdometry::Impl::ImuPredict(int64_t t_ns) const {
  if (!window.imu_enabled()) return std::nullopt;
  const auto state = window.KeyframeImuState(last_kf);
  const auto t0 = kf_t.find(last_kf);
  if (!state || t0 == kf_t.end() || t_ns <= t0->second) return std::nullopt;
  auto pre = PreintegrateBetween(imu, t0->second, t_ns, options.imu.preintegration, state->bias);
  if (!pre.ok()) return std::nullopt;
  return PredictImuState(*pre, *state, window.gravity_world()).world_from_imu * imu_from_cam;
}

// The new keyframe `id` (already in the window, last_kf still the previous one): its speed-bias
// state predicted by the IMU and the IMU factor from the previous keyframe.
void RgbdOdometry::Impl::LinkNewKeyframe(uint64_t id) {
  if (!window.imu_enabled()) return;
  const auto state = window.KeyframeImuState(last_kf);
  const auto t0 = kf_t.find(last_kf);
  if (!state || t0 == kf_t.end() || !window.HasKeyframe(last_kf) || last_kf >= id) return;
  auto pre = PreintegrateBetween(imu, t0->second, cur_t, options.imu.preintegration, state->bias);
  if (!pre.ok()) {
    // The IMU stream does not cover the interval: visual only until the next initialization.
    window.DisableImu();
    return;
  }
  const ImuState predicted = PredictImuState(*pre, *state, window.gravity_world());
  window.SetSpeedBias(id, predicted.velocity_world, state->bias);
  window.AddImuFactor(last_kf, id, std::move(*pre));
}

// The initialization's keyframes, oldest first (OdometryImuOptions::init_*): history keyframes
// before the window, then all window keyframes. Empty when they span less than init_min_duration_s.
std::vector<uint64_t> RgbdOdometry::Impl::ImuInitKeyframes() const {
  const auto& poses = window.keyframe_poses();
  const uint64_t first_window = poses.begin()->first;
  const int64_t t_last = kf_t.at(poses.rbegin()->first);
  const auto seconds = [](int64_t ns) { return static_cast<double>(ns) * 1e-9; };
  std::vector<uint64_t> ids;
  for (const auto& [id, pose] : kf_pose_history) {
    if (id >= first_window) break;
    const int64_t t = kf_t.at(id);
    if (seconds(t_last - t) > options.imu.init_max_duration_s) continue;
    if (!ids.empty() && seconds(t - kf_t.at(ids.back())) < options.imu.init_min_interval_s) continue;
    ids.push_back(id);
  }
  for (const auto& entry : poses) ids.push_back(entry.first);
  if (seconds(t_last - kf_t.at(ids.front())) < options.imu.init_min_duration_s) return {};
  return ids;
}

// Depth-aided initialization over ImuInitKeyframes(); on success the window becomes visual-inertial
// in place (poses unchanged, gravity in their world frame).
void RgbdOdometry::Impl::TryInitializeImu(size_t index) {
  const auto& poses = window.keyframe_poses();
  for (const auto& [id, pose] : poses) kf_pose_history[id] = pose;
  if (static_cast<int>(poses.size()) < options.imu.init_min_keyframes) return;
  const std::vector<uint64_t> ids = ImuInitKeyframes();
  if (ids.empty()) {
    imu_info.last_failure = "keyframes span less than " + std::to_string(options.imu.init_min_duration_s) + " s";
    return;
  }
  std::vector<Rigid3d> world_from_cam;
  std::vector<ImuPreintegration> pres;
  for (size_t k = 0; k < ids.size(); ++k) {
    if (k > 0) {
      auto pre = PreintegrateBetween(imu, kf_t.at(ids[k - 1]), kf_t.at(ids[k]), options.imu.preintegration, ImuBias());
      if (!pre.ok()) return;
      pres.push_back(std::move(*pre));
    }
    world_from_cam.push_back(kf_pose_history.at(ids[k]));
  }
  ++imu_info.attempts;
  imu_info.result = InitializeVisualInertial(world_from_cam, &pres, imu_from_cam, options.imu.initialization);
  const ImuInitializationResult& r = imu_info.result;
  if (!r.success) {
    imu_info.last_failure = r.reason;
    return;
  }
  ImuBias bias;
  bias.gyro = r.gyro_bias;
  struct WindowImuFactor {
    uint64_t from, to;
    ImuPreintegration pre;
  };
  std::vector<WindowImuFactor> factors;  // between consecutive window keyframes, at the estimated bias
  std::optional<uint64_t> prev;
  for (const auto& entry : poses) {
    if (prev) {
      auto pre = PreintegrateBetween(imu, kf_t.at(*prev), kf_t.at(entry.first), options.imu.preintegration, bias);
      if (!pre.ok()) return;
      factors.push_back({*prev, entry.first, std::move(*pre)});
    }
    prev = entry.first;
  }
  window.EnableImu(r.gravity_world, imu_from_cam);
  for (size_t k = 0; k < ids.size(); ++k)
    if (window.HasKeyframe(ids[k])) window.SetSpeedBias(ids[k], r.velocities_world[k], bias);
  for (auto& f : factors) window.AddImuFactor(f.from, f.to, std::move(f.pre));
  kf_pose_history.clear();
  imu_info.initialized = true;
  imu_info.frame_index = index;
  imu_info.t_ns = cur_t;
}

// Vision failed with VIO active: the frame is posed by the IMU; with enough depth features it
// becomes a keyframe whose landmarks are new (linked to the window by its IMU factor). False when
// VIO is not active or the failure lasted longer than imu.max_inertial_s.
bool RgbdOdometry::Impl::TrackInertial(size_t index, Rigid3d* pose, FrameResult* res) {
  if (!VioActive()) return false;
  if (!inertial_since) inertial_since = cur_t;
  if (static_cast<double>(cur_t - *inertial_since) * 1e-9 > options.imu.max_inertial_s) return false;
  const auto predicted = ImuPredict(cur_t);
  if (!predicted) return false;
  *pose = *predicted;
  res->state = TrackingState::kInertial;
  if (res->num_with_depth >= options.min_init_features) {
    Stopwatch watch;
    corr.clear();
    corr_feature.clear();
    outlier_set.clear();
    AddKeyframe(index, PoseEstimate(), pose);
    res->is_keyframe = true;
    res->backend_ms = watch.ElapsedMs();
  }
  return true;
}

// A new keyframe's images for the fallback (only the last fallback.keyframes are kept).
void RgbdOdometry::Impl::KeepFallbackKeyframe(uint64_t id, const GrayImage& gray, const DepthImage& depth,
                                              const GrayImage* mask) {
  if (!options.keyframe_fallback.enabled) return;
  FallbackKeyframe kf;
  kf.id = id;
  kf.gray = gray;
  kf.depth = depth;
  if (mask != nullptr) kf.mask = *mask;
  fallback_kfs.push_back(std::move(kf));
  while (fallback_kfs.size() > static_cast<size_t>(options.keyframe_fallback.keyframes)) fallback_kfs.pop_front();
}

// PnP failed: the frame's ORB features against the kept keyframes' (newest first) by loop
// closure's verification; the first that passes poses the frame, which becomes a keyframe with
// the landmarks it still tracks within the PnP threshold and new ones from its depth (state
// RECOVERED). False when the fallback is off or no keyframe passes.
bool RgbdOdometry::Impl::TrackFromKeyframes(size_t index, const GrayImage& gray, const DepthImage& depth,
                                            const GrayImage* mask, Rigid3d* pose, FrameResult* res) {
  if (!options.keyframe_fallback.enabled || fallback_kfs.empty()) return false;
  Stopwatch watch;
  const LoopFeatures current = ExtractLoopFeatures(gray, depth, camera, options.keyframe_fallback.orb, mask);
  LoopDetectorOptions verify;
  verify.min_inliers = options.keyframe_fallback.min_inliers;
  verify.match_ratio = options.keyframe_fallback.match_ratio;
  std::optional<Rigid3d> found;
  for (auto it = fallback_kfs.rbegin(); it != fallback_kfs.rend() && !found; ++it) {
    if (!window.HasKeyframe(it->id)) continue;
    if (!it->orb) {
      const GrayImage* kf_mask = it->mask.empty() ? nullptr : &it->mask;
      it->orb = ExtractLoopFeatures(it->gray, it->depth, camera, options.keyframe_fallback.orb, kf_mask);
    }
    const auto match = MatchLoopFeatures(current, *it->orb, camera, verify);
    if (match) found = window.keyframe_poses().at(it->id) * match->query_from_match.Inverse();
  }
  res->tracking_ms += watch.ElapsedMs();
  if (!found) return false;
  // The tracked landmarks that agree with the pose stay (observations of the new keyframe).
  PoseEstimate est;
  est.ok = true;
  est.world_from_cam = *found;
  est.inliers.assign(corr.size(), 0);
  const Rigid3d cam_from_world = found->Inverse();
  const double threshold = options.pose.inlier_threshold_px / focal;
  for (size_t k = 0; k < corr.size(); ++k) {
    const Eigen::Vector3d p = cam_from_world * corr[k].p_world;
    if (!(p.z() > 0) || (p.head<2>() / p.z() - corr[k].xy).norm() > threshold) continue;
    est.inliers[k] = 1;
    ++est.num_inliers;
  }
  res->num_inliers = est.num_inliers;
  RemoveOutliers(est);
  *pose = *found;
  Stopwatch backend;
  AddKeyframe(index, est, pose);
  res->backend_ms = backend.ElapsedMs();
  res->is_keyframe = true;
  res->state = TrackingState::kRecovered;
  have_prev = false;
  return true;
}

RgbdOdometry::RgbdOdometry(const OdometryOptions& options, const Camera& camera)
    : impl_(std::make_unique<Impl>(options, camera)) {}

RgbdOdometry::~RgbdOdometry() = default;

FrameResult RgbdOdometry::Process(size_t index, int64_t t_ns, const GrayImage& gray, const DepthImage& depth,
                                  const GrayImage* mask) {
  Impl& m = *impl_;
  FrameResult res;
  res.index = index;
  res.t_ns = t_ns;
  m.cur_t = t_ns;
  m.frame_gray = &gray;
  m.frame_depth = &depth;
  m.frame_mask = mask;
  m.FrontEnd(gray, depth, mask, &res);

  if (!m.initialized) {
    const Rigid3d pose = m.records.empty() ? Rigid3d::Identity() : m.CarriedPose();
    if (m.Initialize(index, pose, m.features, m.depths)) {
      res.state = m.ever_initialized ? TrackingState::kReinitialized : TrackingState::kTracking;
      res.is_keyframe = true;
      m.ever_initialized = true;
      m.have_prev = false;
    } else {
      res.state = m.ever_initialized ? TrackingState::kLost : TrackingState::kNotInitialized;
    }
    return m.Finish(pose, &res);
  }

  m.ForgetLostFeatures();
  const PoseEstimate est = m.TrackPose(index, &res);
  if (!est.ok) {
    Rigid3d inertial_pose;
    if (m.TrackInertial(index, &inertial_pose, &res)) return m.Finish(inertial_pose, &res);
    m.inertial_since.reset();
    Rigid3d recovered_pose;
    if (m.TrackFromKeyframes(index, gray, depth, mask, &recovered_pose, &res)) return m.Finish(recovered_pose, &res);
    // Tracking lost: re-initialize from depth at this frame, continuing from the last pose.
    m.initialized = false;
    m.tracker.Remove({});
    const Rigid3d pose = m.CarriedPose();
    if (m.Initialize(index, pose, m.features, m.depths)) {
      res.state = TrackingState::kReinitialized;
      res.is_keyframe = true;
      m.have_prev = false;
    } else {
      m.window.Reset();
      res.state = TrackingState::kLost;
    }
    return m.Finish(pose, &res);
  }

  m.inertial_since.reset();
  m.RemoveOutliers(est);
  Rigid3d pose = est.world_from_cam;
  res.state = TrackingState::kTracking;
  ++m.frames_since_kf;
  if (m.NeedKeyframe(pose, est)) {
    Stopwatch watch;
    m.AddKeyframe(index, est, &pose);
    res.is_keyframe = true;
    res.backend_ms = watch.ElapsedMs();
  }
  return m.Finish(pose, &res);
}

void RgbdOdometry::SetImu(ImuSamples samples, const Rigid3d& imu_from_cam) {
  Impl& m = *impl_;
  SEMSLAM_CHECK_MSG(m.records.empty(), "SetImu after the first Process");
  std::sort(samples.begin(), samples.end(), [](const ImuSample& a, const ImuSample& b) { return a.t_ns < b.t_ns; });
  m.imu = std::move(samples);
  m.imu_from_cam = imu_from_cam;
  m.has_imu = !m.imu.empty();
  m.imu_info.enabled = m.has_imu;
}

const ImuInitializationInfo& RgbdOdometry::imu_initialization() const { return impl_->imu_info; }

std::vector<Rigid3d> RgbdOdometry::FinalPoses() const {
  const Impl& m = *impl_;
  std::map<uint64_t, Rigid3d> kf;
  for (const auto& [id, pose] : m.window.retired_keyframes()) kf[id] = pose;
  for (const auto& [id, pose] : m.window.keyframe_poses()) kf[id] = pose;
  std::vector<Rigid3d> out;
  out.reserve(m.records.size());
  for (const Impl::FrameRecord& r : m.records) {
    if (r.anchor && kf.count(*r.anchor)) {
      out.push_back(kf.at(*r.anchor) * r.kf_from_frame);
    } else {
      out.push_back(r.pose_at_tracking);
    }
  }
  return out;
}

std::vector<size_t> RgbdOdometry::KeyframeIndices() const {
  std::vector<size_t> out;
  for (size_t i = 0; i < impl_->records.size(); ++i)
    if (impl_->records[i].is_keyframe) out.push_back(i);
  return out;
}

}  // namespace semslam::vio
