// ORB features of keyframes, the inverted-index keyframe database, and the causal loop detector
// (normalized scores, temporal consistency, PnP RANSAC verification with depth).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "semslam/vio/loop_closure.h"

namespace semslam::vio {

Status OrbExtractionOptions::Check() const {
  if (max_features < 10) return InvalidArgument("loop_closure.orb max_features must be >= 10");
  if (pyramid_levels < 1) return InvalidArgument("loop_closure.orb pyramid_levels must be >= 1");
  if (!(scale_factor > 1.0)) return InvalidArgument("loop_closure.orb scale_factor must be > 1");
  if (fast_threshold < 1) return InvalidArgument("loop_closure.orb fast_threshold must be >= 1");
  return Status::Ok();
}

Status LoopDetectorOptions::Check() const {
  SEMSLAM_RETURN_IF_ERROR(orb.Check());
  if (min_keyframe_gap < 1) return InvalidArgument("loop_closure min_keyframe_gap must be >= 1");
  if (!(min_time_gap_s >= 0)) return InvalidArgument("loop_closure min_time_gap_s must be >= 0");
  if (!(min_normalized_score > 0)) return InvalidArgument("loop_closure min_normalized_score must be > 0");
  if (!(min_prior_score >= 0)) return InvalidArgument("loop_closure min_prior_score must be >= 0");
  if (max_candidates < 1) return InvalidArgument("loop_closure max_candidates must be >= 1");
  if (consistency_queries < 1) return InvalidArgument("loop_closure consistency_queries must be >= 1");
  if (consistency_window < 0) return InvalidArgument("loop_closure consistency_window must be >= 0");
  if (!(match_ratio > 0 && match_ratio <= 1)) return InvalidArgument("loop_closure match_ratio must be in (0, 1]");
  if (max_match_distance < 1 || max_match_distance > 256)
    return InvalidArgument("loop_closure max_match_distance must be in [1, 256]");
  if (!(ransac_reprojection_px > 0)) return InvalidArgument("loop_closure ransac_reprojection_px must be > 0");
  if (ransac_iterations < 1) return InvalidArgument("loop_closure ransac_iterations must be >= 1");
  if (min_inliers < 6) return InvalidArgument("loop_closure min_inliers must be >= 6");
  if (!(min_inlier_ratio >= 0 && min_inlier_ratio <= 1))
    return InvalidArgument("loop_closure min_inlier_ratio must be in [0, 1]");
  if (!(depth_agreement_m >= 0 && depth_agreement_rel >= 0))
    return InvalidArgument("loop_closure depth_agreement_m / depth_agreement_rel must be >= 0");
  if (!(min_depth_agreement >= 0 && min_depth_agreement <= 1))
    return InvalidArgument("loop_closure min_depth_agreement must be in [0, 1]");
  return Status::Ok();
}

LoopFeatures ExtractLoopFeatures(const GrayImage& gray, const DepthImage& depth, const Camera& camera,
                                 const OrbExtractionOptions& options, const GrayImage* mask) {
  LoopFeatures f;
  if (gray.empty()) return f;
  const cv::Mat image(gray.height(), gray.width(), CV_8UC1, const_cast<uint8_t*>(gray.data()));
  cv::Mat cv_mask;
  if (mask != nullptr && !mask->empty())
    cv_mask = cv::Mat(mask->height(), mask->width(), CV_8UC1, const_cast<uint8_t*>(mask->data()));
  auto orb = cv::ORB::create(options.max_features, static_cast<float>(options.scale_factor), options.pyramid_levels,
                             31, 0, 2, cv::ORB::HARRIS_SCORE, 31, options.fast_threshold);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  orb->detectAndCompute(image, cv_mask, keypoints, descriptors);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const cv::Point2f& p = keypoints[i].pt;
    OrbDescriptor d;
    std::copy(descriptors.ptr<uint8_t>(static_cast<int>(i)), descriptors.ptr<uint8_t>(static_cast<int>(i)) + 32,
              d.begin());
    Eigen::Vector3d point(nan, nan, nan);
    const int u = static_cast<int>(std::lround(p.x)), v = static_cast<int>(std::lround(p.y));
    if (!depth.empty() && u >= 0 && v >= 0 && u < depth.width() && v < depth.height()) {
      const double z = depth.at(u, v);
      if (z > 0 && std::isfinite(z))
        point = Eigen::Vector3d((p.x - camera.cx) / camera.fx * z, (p.y - camera.cy) / camera.fy * z, z);
    }
    f.pixels.emplace_back(p.x, p.y);
    f.descriptors.push_back(d);
    f.points.push_back(point);
  }
  return f;
}

size_t KeyframeDatabase::Add(const BowVector& bow) {
  const auto id = static_cast<uint32_t>(num_entries_++);
  for (const auto& [word, weight] : bow)
    if (word < inverted_.size()) inverted_[word].push_back({id, weight});
  return id;
}

std::vector<KeyframeDatabase::Result> KeyframeDatabase::Query(const BowVector& bow, size_t max_id,
                                                              size_t max_results) const {
  // DBoW2's L1 score accumulated over shared words: sum |q - w| - |q| - |w|, score = -sum / 2.
  max_id = std::min(max_id, num_entries_);
  scratch_.assign(max_id, 0.0);
  for (const auto& [word, q] : bow) {
    if (word >= inverted_.size()) continue;
    for (const Posting& p : inverted_[word]) {
      if (p.id >= max_id) break;  // postings are in id order
      scratch_[p.id] += std::abs(q - p.weight) - std::abs(q) - std::abs(p.weight);
    }
  }
  std::vector<Result> results;
  for (size_t id = 0; id < max_id; ++id)
    if (scratch_[id] < 0) results.push_back({id, -0.5 * scratch_[id]});
  const size_t keep = std::min(max_results, results.size());
  std::partial_sort(results.begin(), results.begin() + static_cast<std::ptrdiff_t>(keep), results.end(),
                    [](const Result& a, const Result& b) { return a.score > b.score || (a.score == b.score && a.id < b.id); });
  results.resize(keep);
  return results;
}

namespace {

bool LoopPointsAgree(const Rigid3d& query_from_match, const Eigen::Vector3d& match_point,
                     const Eigen::Vector3d& query_point, const LoopDetectorOptions& o) {
  return (query_from_match * match_point - query_point).norm() <= o.depth_agreement_m + o.depth_agreement_rel * query_point.z();
}

}  // namespace

Rigid3d RefineLoopPoseWithDepth(const LoopFeatures& q, const LoopFeatures& m, const std::vector<size_t>& query_of,
                                const std::vector<size_t>& match_of, const std::vector<int>& inliers,
                                const Rigid3d& pnp, const Camera& camera, const LoopDetectorOptions& o) {
  std::vector<int> pairs;
  for (int idx : inliers) {
    const Eigen::Vector3d& qp = q.points[query_of[idx]];
    if (std::isfinite(qp.z()) && LoopPointsAgree(pnp, m.points[match_of[idx]], qp, o)) pairs.push_back(idx);
  }
  if (pairs.size() < 6) return pnp;
  Eigen::Matrix3Xd src(3, pairs.size()), dst(3, pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    src.col(k) = m.points[match_of[pairs[k]]];
    dst.col(k) = q.points[query_of[pairs[k]]];
  }
  const Eigen::Matrix4d t = Eigen::umeyama(src, dst, false);
  const Rigid3d aligned = Rigid3d::FromMatrix(t);
  int within = 0;
  for (int idx : inliers) {
    const Eigen::Vector3d p = aligned * m.points[match_of[idx]];
    if (!(p.z() > 0)) continue;
    const Eigen::Vector2d uv(camera.fx * p.x() / p.z() + camera.cx, camera.fy * p.y() / p.z() + camera.cy);
    if ((uv - q.pixels[query_of[idx]].cast<double>()).norm() <= o.ransac_reprojection_px) ++within;
  }
  return within >= o.min_inliers ? aligned : pnp;
}

LoopDetector::LoopDetector(const Vocabulary* vocabulary, const LoopDetectorOptions& options, const Camera& camera)
    : vocabulary_(vocabulary), options_(options), camera_(camera), database_(vocabulary->num_words()) {}

std::optional<LoopConstraint> LoopDetector::AddKeyframe(int64_t t_ns, LoopFeatures features) {
  const auto start = std::chrono::steady_clock::now();
  const size_t id = keyframes_.size();
  BowVector bow = vocabulary_->Transform(features.descriptors);
  std::vector<KeyframeDatabase::Result> candidates;
  if (id > 0) {
    ++stats_.queries;
    const double prior = BowScore(bow, keyframes_[id - 1].bow);
    // Eligible matches: at least min_keyframe_gap keyframes and min_time_gap_s older.
    size_t max_id = id > static_cast<size_t>(options_.min_keyframe_gap) ? id - options_.min_keyframe_gap : 0;
    const auto gap_ns = static_cast<int64_t>(options_.min_time_gap_s * 1e9);
    while (max_id > 0 && t_ns - keyframes_[max_id - 1].t_ns < gap_ns) --max_id;
    if (prior >= options_.min_prior_score && max_id > 0) {
      for (const auto& r : database_.Query(bow, max_id, options_.max_candidates))
        if (r.score / prior >= options_.min_normalized_score) candidates.push_back({r.id, r.score / prior});
    }
  }
  stats_.query_ms_total += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  consistent_.push_back(candidates.empty() ? std::nullopt : std::optional<size_t>(candidates.front().id));
  // Temporal consistency: the previous consistency_queries - 1 queries found candidates near this one.
  bool consistent = !candidates.empty();
  for (int back = 1; consistent && back < options_.consistency_queries; ++back) {
    if (consistent_.size() < static_cast<size_t>(back) + 1) {
      consistent = false;
      break;
    }
    const auto& previous = consistent_[consistent_.size() - 1 - back];
    consistent = previous.has_value() &&
                 std::abs(static_cast<double>(*previous) - static_cast<double>(candidates.front().id)) <=
                     options_.consistency_window;
  }
  keyframes_.push_back({t_ns, std::move(features), bow});
  database_.Add(bow);
  stats_.candidates += candidates.size();
  if (!consistent) return std::nullopt;
  return VerifyCandidates(id, candidates);
}

std::optional<LoopConstraint> LoopDetector::AddRelocalizationKeyframe(int64_t t_ns, LoopFeatures features,
                                                                      size_t segment_begin) {
  const auto start = std::chrono::steady_clock::now();
  const size_t id = keyframes_.size();
  BowVector bow = vocabulary_->Transform(features.descriptors);
  std::vector<KeyframeDatabase::Result> candidates;
  if (segment_begin > 0) {
    ++stats_.queries;
    candidates = database_.Query(bow, std::min(segment_begin, id), options_.max_candidates);
  }
  stats_.query_ms_total += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  consistent_.push_back(std::nullopt);  // the loop queries' consistency does not reach across a loss
  keyframes_.push_back({t_ns, std::move(features), bow});
  database_.Add(bow);
  stats_.candidates += candidates.size();
  if (candidates.empty()) return std::nullopt;
  return VerifyCandidates(id, candidates);
}

std::optional<LoopConstraint> LoopDetector::VerifyCandidates(size_t query,
                                                             const std::vector<KeyframeDatabase::Result>& candidates) {
  const auto verify_start = std::chrono::steady_clock::now();
  std::optional<LoopConstraint> loop;
  for (const auto& c : candidates) {
    ++stats_.verified;
    loop = Verify(query, c.id);
    if (loop) {
      loop->score = c.score;
      break;
    }
  }
  stats_.verify_ms_total +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - verify_start).count();
  if (loop) {
    ++stats_.accepted;
  } else {
    ++stats_.rejected;
  }
  return loop;
}

std::optional<FeaturePoseMatch> MatchLoopFeatures(const LoopFeatures& q, const LoopFeatures& m, const Camera& camera,
                                                  const LoopDetectorOptions& options) {
  // Query descriptor -> nearest match descriptor with a 3D point (ratio test, distance cap).
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  std::vector<size_t> query_of, match_of;
  for (size_t i = 0; i < q.descriptors.size(); ++i) {
    int best = 257, second = 257;
    size_t arg = 0;
    for (size_t j = 0; j < m.descriptors.size(); ++j) {
      if (!std::isfinite(m.points[j].z())) continue;
      const int d = HammingDistance(q.descriptors[i], m.descriptors[j]);
      if (d < best) {
        second = best, best = d, arg = j;
      } else if (d < second) {
        second = d;
      }
    }
    if (best > options.max_match_distance || best >= options.match_ratio * second) continue;
    const Eigen::Vector3d& p = m.points[arg];
    object.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    image.emplace_back(q.pixels[i].x(), q.pixels[i].y());
    query_of.push_back(i);
    match_of.push_back(arg);
  }
  if (static_cast<int>(object.size()) < options.min_inliers) return std::nullopt;
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  const bool ok = cv::solvePnPRansac(object, image, k, cv::noArray(), rvec, tvec, false, options.ransac_iterations,
                                     static_cast<float>(options.ransac_reprojection_px), 0.999, inliers,
                                     cv::SOLVEPNP_EPNP);
  if (!ok || static_cast<int>(inliers.size()) < options.min_inliers ||
      inliers.size() < options.min_inlier_ratio * object.size())
    return std::nullopt;
  // Least-squares refinement on the inliers (EPnP's estimate from the inlier set is linear).
  std::vector<cv::Point3f> inlier_object;
  std::vector<cv::Point2f> inlier_image;
  for (int idx : inliers) inlier_object.push_back(object[idx]), inlier_image.push_back(image[idx]);
  cv::solvePnPRefineLM(inlier_object, inlier_image, k, cv::noArray(), rvec, tvec);
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  Eigen::Matrix3d rot;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) rot(a, b) = r(a, b);
  const Rigid3d query_from_match(Eigen::Quaterniond(rot).normalized(),
                                 Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
  // The query's own depth must agree: the matched point moved into the query camera lies within
  // depth_agreement_m + depth_agreement_rel z of the query's back-projected point, at
  // min_depth_agreement of the inliers that have depth on both sides.
  int with_depth = 0, agree = 0;
  for (int idx : inliers) {
    const Eigen::Vector3d& qp = q.points[query_of[idx]];
    if (!std::isfinite(qp.z())) continue;
    ++with_depth;
    const Eigen::Vector3d predicted = query_from_match * m.points[match_of[idx]];
    if ((predicted - qp).norm() <= options.depth_agreement_m + options.depth_agreement_rel * qp.z()) ++agree;
  }
  if (agree < options.min_depth_agreement * with_depth) return std::nullopt;
  // With depth on both sides the 3D-3D alignment of the agreeing inliers (Umeyama, no scale) is
  // better conditioned than PnP on a small view overlap; it replaces the PnP pose when it keeps
  // min_inliers of the inliers within the reprojection threshold.
  FeaturePoseMatch result;
  result.query_from_match = RefineLoopPoseWithDepth(q, m, query_of, match_of, inliers, query_from_match, camera, options);
  result.inliers = static_cast<int>(inliers.size());
  result.matches = static_cast<int>(object.size());
  return result;
}

std::optional<LoopConstraint> LoopDetector::Verify(size_t query, size_t match) const {
  const auto found = MatchLoopFeatures(keyframes_[query].features, keyframes_[match].features, camera_, options_);
  if (!found) return std::nullopt;
  LoopConstraint c;
  c.query = query;
  c.match = match;
  c.match_from_query = found->query_from_match.Inverse();
  c.inliers = found->inliers;
  return c;
}
}  // namespace semslam::vio
