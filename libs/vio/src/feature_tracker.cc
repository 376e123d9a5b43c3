#include "semslam/vio/feature_tracker.h"

#include "semslam/core/timer.h"
#include "rotation_prior.h"

#include <algorithm>
#include <numeric>
#include <unordered_set>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace semslam::vio {

const char* DetectorTypeName(DetectorType type) {
  switch (type) {
    case DetectorType::kFast:
      return "fast";
    case DetectorType::kShiTomasi:
      return "shi_tomasi";
    case DetectorType::kOrb:
      return "orb";
  }
  return "?";
}

Expected<DetectorType> ParseDetectorType(const std::string& name) {
  if (name == "fast") return DetectorType::kFast;
  if (name == "shi_tomasi" || name == "shitomasi" || name == "gftt") return DetectorType::kShiTomasi;
  if (name == "orb") return DetectorType::kOrb;
  return InvalidArgument("unknown detector '" + name + "' (expected fast, shi_tomasi or orb)");
}

Status FeatureTrackerOptions::Check() const {
  if (max_features <= 0) return InvalidArgument("tracker.max_features must be > 0");
  if (min_distance_px < 1) return InvalidArgument("tracker.min_distance_px must be >= 1");
  if (fast_threshold < 1 || fast_min_threshold < 1 || fast_min_threshold > fast_threshold)
    return InvalidArgument("tracker.fast_threshold / fast_min_threshold must satisfy 1 <= min <= threshold");
  if (fast_max_threshold < fast_threshold) return InvalidArgument("tracker.fast_max_threshold must be >= fast_threshold");
  if (!(detect_below_fraction > 0 && detect_below_fraction <= 1))
    return InvalidArgument("tracker.detect_below_fraction must be in (0,1]");
  if (!(shi_tomasi_quality > 0 && shi_tomasi_quality < 1))
    return InvalidArgument("tracker.shi_tomasi_quality must be in (0,1)");
  if (klt_window_px < 5 || klt_window_px % 2 == 0) return InvalidArgument("tracker.klt_window_px must be odd and >= 5");
  if (klt_pyramid_levels < 0 || klt_pyramid_levels > 6)
    return InvalidArgument("tracker.klt_pyramid_levels must be in [0,6]");
  if (klt_max_iterations < 1) return InvalidArgument("tracker.klt_max_iterations must be >= 1");
  if (fb_pyramid_levels < 0 || fb_pyramid_levels > klt_pyramid_levels)
    return InvalidArgument("tracker.fb_pyramid_levels must be in [0, klt_pyramid_levels]");
  if (klt_predicted_levels < -1 || klt_predicted_levels > klt_pyramid_levels)
    return InvalidArgument("tracker.klt_predicted_levels must be in [-1, klt_pyramid_levels]");
  if (border_px < 0) return InvalidArgument("tracker.border_px must be >= 0");
  if (rotation_prior_width_px < 16 || rotation_prior_width_px > 640)
    return InvalidArgument("tracker.rotation_prior_width_px must be in [16, 640]");
  return Status::Ok();
}

struct FeatureTracker::Impl {
  // Pyramids (with derivatives) of the previous and current frame. The current one is built once
  // per frame into the buffers of the frame before last (no reallocation), used for the forward
  // and backward KLT passes, then becomes the previous one.
  std::vector<cv::Mat> prev_pyramid, cur_pyramid;
  bool has_prev = false;
  Eigen::Vector2d median_flow = Eigen::Vector2d::Zero();  // of the features tracked into the previous frame
  cv::Ptr<cv::ORB> orb;
  int fast_threshold = -1;  // starting FAST threshold of the next detection (-1: options' value)
  // Rotation prior (options.rotation_prior): small blurry images of the previous and current
  // frame, this frame's rotation from the previous one and the previous frame's.
  internal::RotationPriorImage prev_small, cur_small;
  std::optional<Eigen::Matrix3d> rotation, last_rotation;

  // The frame being tracked (valid during Track).
  cv::Mat image, usable;  // gray image; mask (empty: everything usable)
  cv::Mat occupancy;      // 0 where no new corner may go (masked, border, near a feature)
  int w = 0, h = 0;
  Stopwatch stage;        // times the phases into TrackStats
};

FeatureTracker::FeatureTracker(const FeatureTrackerOptions& options, const Camera& camera)
    : options_(options), camera_(camera), impl_(std::make_unique<Impl>()) {}

FeatureTracker::~FeatureTracker() = default;

void FeatureTracker::Reset() {
  features_.clear();
  impl_->fast_threshold = -1;
  impl_->has_prev = false;
  impl_->median_flow.setZero();
  impl_->prev_small = internal::RotationPriorImage();
  impl_->rotation.reset();
  impl_->last_rotation.reset();
}

std::optional<Eigen::Matrix3d> FeatureTracker::last_rotation() const { return impl_->rotation; }

void FeatureTracker::Remove(const std::vector<uint64_t>& ids) {
  if (ids.empty()) return;
  std::unordered_set<uint64_t> drop(ids.begin(), ids.end());
  features_.erase(
      std::remove_if(features_.begin(), features_.end(), [&](const Feature& f) { return drop.count(f.id) > 0; }),
      features_.end());
}

namespace {

Eigen::Vector2d Normalize(const Camera& camera, const Eigen::Vector2d& uv) {
  const Eigen::Vector2d xy_d((uv.x() - camera.cx) / camera.fx, (uv.y() - camera.cy) / camera.fy);
  if (!camera.HasDistortion()) return xy_d;
  const auto xy = camera.Undistort(xy_d);
  return xy ? *xy : xy_d;
}

// The pixel uv moved by the rotation R (cur_from_prev) of the camera: K R K^-1 through the camera
// model (undistort, rotate the ray, distort).
cv::Point2f RotatedPixel(const Camera& camera, const Eigen::Matrix3d& R, const Eigen::Vector2d& uv) {
  const Eigen::Vector2d xy = Normalize(camera, uv);
  const Eigen::Vector3d ray = R * Eigen::Vector3d(xy.x(), xy.y(), 1.0);
  if (ray.z() <= 1e-6) return cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
  Eigen::Vector2d p = ray.head<2>() / ray.z();
  if (camera.HasDistortion()) p = camera.Distort(p);
  return cv::Point2f(static_cast<float>(camera.fx * p.x() + camera.cx), static_cast<float>(camera.fy * p.y() + camera.cy));
}

bool Inside(const cv::Point2f& p, int w, int h, int border) {
  return p.x >= border && p.y >= border && p.x < w - 1 - border && p.y < h - 1 - border;
}

// KLT (forward, then the backward check) of the features `idx` from `prev_pts` to the guesses in
// `cur_pts` (updated); `ok[k]` says whether feature idx[k] passed.
struct KltPass {
  const FeatureTrackerOptions& options;
  const std::vector<cv::Mat>& prev_pyramid;
  const std::vector<cv::Mat>& pyramid;
  int w, h;

  void operator()(const std::vector<size_t>& idx, int levels, const std::vector<cv::Point2f>& prev_pts,
                  std::vector<cv::Point2f>* cur_pts, std::vector<uchar>* ok) const {
    const cv::Size window(options.klt_window_px, options.klt_window_px);
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.klt_max_iterations, 0.01);
    const int fb_levels = std::min(options.fb_pyramid_levels, options.klt_pyramid_levels);
    std::vector<cv::Point2f> p0, p1, back;
    p0.reserve(idx.size());
    p1.reserve(idx.size());
    for (size_t i : idx) {
      p0.push_back(prev_pts[i]);
      p1.push_back((*cur_pts)[i]);
    }
    std::vector<uchar> status, back_status;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(prev_pyramid, pyramid, p0, p1, status, err, window, levels, criteria,
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    if (options.fb_max_error_px > 0) {
      back = p0;
      cv::calcOpticalFlowPyrLK(pyramid, prev_pyramid, p1, back, back_status, err, window, fb_levels, criteria,
                               cv::OPTFLOW_USE_INITIAL_FLOW);
    }
    ok->assign(idx.size(), 0);
    for (size_t k = 0; k < idx.size(); ++k) {
      (*cur_pts)[idx[k]] = p1[k];
      bool good = status[k] && Inside(p1[k], w, h, options.border_px);
      if (good && options.fb_max_error_px > 0) {
        const double dx = back[k].x - p0[k].x, dy = back[k].y - p0[k].y;
        good = back_status[k] && dx * dx + dy * dy <= options.fb_max_error_px * options.fb_max_error_px;
      }
      (*ok)[k] = good ? 1 : 0;
    }
  }
};

// FAST with the threshold adaptation of FeatureTrackerOptions (fast_* options); updates the
// starting threshold of the next detection.
std::vector<cv::KeyPoint> DetectFast(const cv::Mat& image, int wanted, const FeatureTrackerOptions& options,
                                     int* next_threshold) {
  std::vector<cv::KeyPoint> keypoints;
  const int start = *next_threshold > 0 ? *next_threshold : options.fast_threshold;
  int threshold = start;
  while (true) {
    keypoints.clear();
    cv::FAST(image, keypoints, threshold, true);
    if (static_cast<int>(keypoints.size()) >= 2 * wanted || threshold <= options.fast_min_threshold) break;
    // Too few: back to the configured threshold first, then halve (as without adaptation).
    threshold = threshold > options.fast_threshold ? options.fast_threshold
                                                   : std::max(options.fast_min_threshold, threshold / 2);
  }
  *next_threshold = options.fast_threshold;
  if (options.fast_surplus_factor > 0 && threshold == start) {
    const double found = static_cast<double>(keypoints.size());
    if (found > options.fast_surplus_factor * options.max_features)
      *next_threshold = std::min(options.fast_max_threshold, start + 5);
    else if (found > 0.5 * options.fast_surplus_factor * options.max_features)
      *next_threshold = start;  // keep
    else
      *next_threshold = std::max(options.fast_threshold, start - 5);
  }
  return keypoints;
}

// Up to `wanted` keypoints on free pixels, strongest first, each occupying a min_distance disc.
std::vector<cv::Point2f> SelectCorners(std::vector<cv::KeyPoint> keypoints, int wanted, int min_distance_px,
                                       cv::Mat* occupancy) {
  const int w = occupancy->cols, h = occupancy->rows;
  // Corners on occupied pixels can never be taken (occupancy only grows): drop them before
  // sorting. Then strongest first; ties broken by position for determinism.
  keypoints.erase(std::remove_if(keypoints.begin(), keypoints.end(),
                                 [&](const cv::KeyPoint& kp) {
                                   const int x = static_cast<int>(std::lround(kp.pt.x)),
                                             y = static_cast<int>(std::lround(kp.pt.y));
                                   return x < 0 || y < 0 || x >= w || y >= h || occupancy->at<uchar>(y, x) == 0;
                                 }),
                  keypoints.end());
  std::stable_sort(keypoints.begin(), keypoints.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
    if (a.response != b.response) return a.response > b.response;
    if (a.pt.y != b.pt.y) return a.pt.y < b.pt.y;
    return a.pt.x < b.pt.x;
  });
  std::vector<cv::Point2f> candidates;
  for (const cv::KeyPoint& kp : keypoints) {
    if (static_cast<int>(candidates.size()) >= wanted) break;
    const cv::Point p(static_cast<int>(std::lround(kp.pt.x)), static_cast<int>(std::lround(kp.pt.y)));
    if (p.x < 0 || p.y < 0 || p.x >= w || p.y >= h || occupancy->at<uchar>(p) == 0) continue;
    candidates.push_back(kp.pt);
    cv::circle(*occupancy, p, min_distance_px, cv::Scalar(0), -1);
  }
  return candidates;
}

}  // namespace

const std::vector<Feature>& FeatureTracker::Track(const GrayImage& gray, const GrayImage* mask) {
  stats_ = TrackStats();
  if (gray.empty()) {
    Reset();
    return features_;
  }
  BuildPyramid(gray, mask);
  EstimateRotation();
  TrackFeatures();
  UpdateMedianFlow();
  stats_.klt_ms = impl_->stage.ElapsedMs();
  impl_->stage.Restart();
  SpreadFeatures();
  stats_.mask_ms = impl_->stage.ElapsedMs();
  impl_->stage.Restart();
  DetectFeatures();
  stats_.detect_ms = impl_->stage.ElapsedMs();
  std::swap(impl_->prev_pyramid, impl_->cur_pyramid);
  std::swap(impl_->prev_small, impl_->cur_small);
  impl_->last_rotation = impl_->rotation;
  impl_->has_prev = true;
  return features_;
}

// The frame's image (and mask) as cv::Mat, and its pyramid with derivatives.
void FeatureTracker::BuildPyramid(const GrayImage& gray, const GrayImage* mask) {
  Impl& m = *impl_;
  m.w = gray.width();
  m.h = gray.height();
  m.image = cv::Mat(m.h, m.w, CV_8UC1, const_cast<uint8_t*>(gray.data()));
  m.usable = cv::Mat();
  if (mask != nullptr && !mask->empty() && mask->width() == m.w && mask->height() == m.h)
    m.usable = cv::Mat(m.h, m.w, CV_8UC1, const_cast<uint8_t*>(mask->data()));
  m.stage.Restart();
  const cv::Size window(options_.klt_window_px, options_.klt_window_px);
  std::vector<cv::Mat>& pyramid = m.cur_pyramid;
  if (!pyramid.empty() && pyramid[0].size() != m.image.size()) pyramid.clear();
  cv::buildOpticalFlowPyramid(m.image, pyramid, window, options_.klt_pyramid_levels, true);
  stats_.pyramid_ms = m.stage.ElapsedMs();
  m.stage.Restart();
}

// The rotation prior: this frame's small blurry image and its rotation from the previous frame,
// started from the previous frame's rotation (constant angular velocity) and from none.
void FeatureTracker::EstimateRotation() {
  Impl& m = *impl_;
  m.rotation.reset();
  if (!options_.rotation_prior) return;
  Stopwatch watch;
  internal::RotationPriorOptions ro;
  ro.width_px = options_.rotation_prior_width_px;
  m.cur_small = internal::MakeRotationPriorImage(m.image, camera_, ro);
  if (m.has_prev && !m.prev_small.empty()) {
    std::vector<Eigen::Matrix3d> guesses{Eigen::Matrix3d::Identity()};
    if (m.last_rotation) guesses.insert(guesses.begin(), *m.last_rotation);
    if (const auto r = internal::AlignRotation(m.prev_small, m.cur_small, guesses, ro)) {
      m.rotation = r->cur_from_prev;
      stats_.rotation_prior = true;
      stats_.rotation_prior_deg = Eigen::AngleAxisd(r->cur_from_prev).angle() * 180.0 / M_PI;
    }
  }
  stats_.rotation_prior_ms = watch.ElapsedMs();
}

// 1. KLT tracking with forward-backward check. Two-stage option: from its own predicted position,
// a feature with a velocity is found by a few coarse levels; features without one (new: only the
// median flow) and those the short pass misses (a sudden change of motion) go through the full
// pyramid, the latter from zero flow.
void FeatureTracker::TrackFeatures() {
  Impl& m = *impl_;
  const bool has_prev = m.has_prev && m.prev_pyramid.size() == m.cur_pyramid.size() &&
                        m.prev_pyramid[0].size() == m.cur_pyramid[0].size();
  if (features_.empty() || !has_prev) {
    features_.clear();
    return;
  }
  const size_t n = features_.size();
  std::vector<cv::Point2f> prev_pts, cur_pts;
  prev_pts.reserve(n);
  cur_pts.reserve(n);
  // With the rotation prior: the constant-velocity guess moved by the change of rotation since the
  // previous frame, and features without a velocity moved by the rotation itself.
  std::optional<Eigen::Matrix3d> change;
  if (m.rotation && m.last_rotation) change = *m.rotation * m.last_rotation->transpose();
  for (const Feature& f : features_) {
    prev_pts.emplace_back(static_cast<float>(f.uv.x()), static_cast<float>(f.uv.y()));
    const bool has_velocity = f.track_length > 1;
    if (options_.klt_predict_flow && has_velocity && change) {
      cur_pts.push_back(RotatedPixel(camera_, *change, f.uv + f.flow_px));
    } else if (options_.klt_predict_flow && !has_velocity && m.rotation) {
      cur_pts.push_back(RotatedPixel(camera_, *m.rotation, f.uv));
    } else {
      Eigen::Vector2d guess = f.uv;
      if (options_.klt_predict_flow) guess += has_velocity ? f.flow_px : m.median_flow;
      cur_pts.emplace_back(static_cast<float>(guess.x()), static_cast<float>(guess.y()));
    }
  }
  const KltPass track{options_, m.prev_pyramid, m.cur_pyramid, m.w, m.h};
  std::vector<uchar> passed(n, 0), ok;
  const bool two_stage = options_.klt_predict_flow && options_.klt_predicted_levels >= 0 &&
                         options_.klt_predicted_levels < options_.klt_pyramid_levels;
  std::vector<size_t> first, full;
  for (size_t i = 0; i < n; ++i) (two_stage && features_[i].track_length > 1 ? first : full).push_back(i);
  if (!first.empty()) {
    track(first, options_.klt_predicted_levels, prev_pts, &cur_pts, &ok);
    for (size_t k = 0; k < first.size(); ++k) {
      passed[first[k]] = ok[k];
      if (ok[k]) continue;
      full.push_back(first[k]);
      // Again from zero flow, or from the rotation's homography when there is a rotation prior.
      cur_pts[first[k]] = m.rotation ? RotatedPixel(camera_, *m.rotation, features_[first[k]].uv) : prev_pts[first[k]];
      ++stats_.klt_retracked;
    }
  }
  if (!full.empty()) {
    track(full, options_.klt_pyramid_levels, prev_pts, &cur_pts, &ok);
    for (size_t k = 0; k < full.size(); ++k) passed[full[k]] = ok[k];
  }
  std::vector<Feature> kept;
  kept.reserve(features_.size());
  for (size_t i = 0; i < features_.size(); ++i) {
    if (!passed[i]) {
      ++stats_.lost_klt;
      continue;
    }
    const int px = static_cast<int>(std::lround(cur_pts[i].x)), py = static_cast<int>(std::lround(cur_pts[i].y));
    if (!m.usable.empty() && m.usable.at<uchar>(py, px) == 0) {
      ++stats_.masked;
      continue;
    }
    Feature f = features_[i];
    const Eigen::Vector2d uv(cur_pts[i].x, cur_pts[i].y);
    f.flow_px = uv - f.uv;
    f.uv = uv;
    f.xy = Normalize(camera_, f.uv);
    ++f.track_length;
    kept.push_back(f);
  }
  features_.swap(kept);
  stats_.tracked = static_cast<int>(features_.size());
}

// Median displacement of the tracked features: the prediction for features new in this frame.
void FeatureTracker::UpdateMedianFlow() {
  impl_->median_flow.setZero();
  if (features_.empty()) return;
  std::vector<double> fx, fy;
  fx.reserve(features_.size());
  fy.reserve(features_.size());
  for (const Feature& f : features_) {
    fx.push_back(f.flow_px.x());
    fy.push_back(f.flow_px.y());
  }
  const size_t mid = fx.size() / 2;
  std::nth_element(fx.begin(), fx.begin() + mid, fx.end());
  std::nth_element(fy.begin(), fy.begin() + mid, fy.end());
  impl_->median_flow = Eigen::Vector2d(fx[mid], fy[mid]);
}

// 2. Minimum-distance mask: longest tracks first keep their place (VINS setMask).
void FeatureTracker::SpreadFeatures() {
  Impl& m = *impl_;
  const int w = m.w, h = m.h;
  m.occupancy = cv::Mat(h, w, CV_8UC1, cv::Scalar(255));
  if (!m.usable.empty()) m.occupancy.setTo(0, m.usable == 0);
  if (options_.border_px > 0) {
    const int b = options_.border_px;
    m.occupancy.rowRange(0, std::min(b, h)).setTo(0);
    m.occupancy.rowRange(std::max(0, h - b - 1), h).setTo(0);
    m.occupancy.colRange(0, std::min(b, w)).setTo(0);
    m.occupancy.colRange(std::max(0, w - b - 1), w).setTo(0);
  }
  std::vector<size_t> order(features_.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return features_[a].track_length > features_[b].track_length; });
  std::vector<Feature> spread;
  spread.reserve(features_.size());
  for (size_t i : order) {
    const Feature& f = features_[i];
    const cv::Point p(static_cast<int>(std::lround(f.uv.x())), static_cast<int>(std::lround(f.uv.y())));
    if (m.occupancy.at<uchar>(p) == 0) continue;  // too close to a longer track (or masked)
    spread.push_back(f);
    cv::circle(m.occupancy, p, options_.min_distance_px, cv::Scalar(0), -1);
  }
  // Keep the original (id) order for determinism of downstream processing.
  std::sort(spread.begin(), spread.end(), [](const Feature& a, const Feature& b) { return a.id < b.id; });
  features_.swap(spread);
}

// 3. New corners where features are missing.
void FeatureTracker::DetectFeatures() {
  Impl& m = *impl_;
  const int wanted = options_.max_features - static_cast<int>(features_.size());
  const bool detect = static_cast<double>(features_.size()) < options_.detect_below_fraction * options_.max_features;
  if (wanted <= 0 || !detect) return;
  std::vector<cv::Point2f> candidates;
  if (options_.detector == DetectorType::kShiTomasi) {
    cv::goodFeaturesToTrack(m.image, candidates, wanted, options_.shi_tomasi_quality, options_.min_distance_px,
                            m.occupancy);
  } else {
    std::vector<cv::KeyPoint> keypoints;
    if (options_.detector == DetectorType::kFast) {
      keypoints = DetectFast(m.image, wanted, options_, &m.fast_threshold);
    } else {
      if (!m.orb) m.orb = cv::ORB::create(std::max(500, 4 * options_.max_features));
      m.orb->detect(m.image, keypoints, m.occupancy);
    }
    candidates = SelectCorners(std::move(keypoints), wanted, options_.min_distance_px, &m.occupancy);
  }
  for (const cv::Point2f& c : candidates) {
    if (!Inside(c, m.w, m.h, options_.border_px)) continue;
    Feature f;
    f.id = next_id_++;
    f.uv = Eigen::Vector2d(c.x, c.y);
    f.xy = Normalize(camera_, f.uv);
    features_.push_back(f);
    ++stats_.detected;
  }
}

}  // namespace semslam::vio
