#include "semslam/vio/pose_estimator.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "semslam/core/alignment.h"
#include "semslam/core/check.h"
#include "semslam/core/so3.h"
#include "semslam/vio/factors.h"

namespace semslam::vio {

Status PoseEstimatorOptions::Check() const {
  if (!(reprojection_sigma_px > 0)) return InvalidArgument("pose.reprojection_sigma_px must be > 0");
  if (!(inlier_threshold_px > 0)) return InvalidArgument("pose.inlier_threshold_px must be > 0");
  if (!(depth_inlier_sigmas > 0)) return InvalidArgument("pose.depth_inlier_sigmas must be > 0");
  if (ransac_max_iterations < 1) return InvalidArgument("pose.ransac_max_iterations must be >= 1");
  if (!(ransac_confidence > 0 && ransac_confidence < 1)) return InvalidArgument("pose.ransac_confidence must be in (0,1)");
  if (min_inliers < 4) return InvalidArgument("pose.min_inliers must be >= 4");
  if (refine_iterations < 0) return InvalidArgument("pose.refine_iterations must be >= 0");
  if (huber_sigmas < 0) return InvalidArgument("pose.huber_sigmas must be >= 0 (0 = no robust loss)");
  return depth_noise.Check();
}

bool AlignPoints(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, Rigid3d* b_from_a) {
  SEMSLAM_CHECK_EQ(a.size(), b.size());
  const Expected<Sim3d> aligned = UmeyamaAlignment(a, b, /*with_scale=*/false, /*require_rotation=*/true);
  if (!aligned.ok()) return false;
  *b_from_a = Rigid3d(aligned->rotation, aligned->translation);
  return true;
}

namespace {

struct Scored {
  int inliers = 0;
  double cost = 0;  // truncated squared error (MSAC)
};

Scored Score(const std::vector<Correspondence>& c, const Rigid3d& pose, double thr_n, const PoseEstimatorOptions& o,
             std::vector<char>* flags) {
  Scored s;
  const double thr2 = thr_n * thr_n;
  if (flags != nullptr) flags->assign(c.size(), 0);
  for (size_t i = 0; i < c.size(); ++i) {
    Eigen::Vector2d r;
    bool in = ReprojectionResidual(pose, c[i].p_world, c[i].xy, 1.0, &r, nullptr, nullptr, 1e-3);
    double e2 = in ? r.squaredNorm() : thr2;
    if (in && e2 >= thr2) in = false;
    if (in && c[i].depth_m > 0) {
      const double z = PointInCamera(pose, c[i].p_world).z();
      if (std::abs(z - c[i].depth_m) > o.depth_inlier_sigmas * o.depth_noise.Sigma(c[i].depth_m)) in = false;
    }
    if (in) {
      ++s.inliers;
      s.cost += e2;
      if (flags != nullptr) (*flags)[i] = 1;
    } else {
      s.cost += thr2;
    }
  }
  return s;
}

bool Better(const Scored& a, const Scored& b) {
  return a.inliers > b.inliers || (a.inliers == b.inliers && a.cost < b.cost);
}

}  // namespace

Rigid3d RefinePose(const std::vector<Correspondence>& c, const std::vector<char>& use, const Rigid3d& start,
                   double focal_px, const PoseEstimatorOptions& o) {
  SEMSLAM_CHECK_EQ(use.size(), c.size());
  Rigid3d pose = start;
  const double sqrt_info = focal_px / o.reprojection_sigma_px;
  for (int it = 0; it < o.refine_iterations; ++it) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Vector6d g = Vector6d::Zero();
    int n = 0;
    for (size_t i = 0; i < c.size(); ++i) {
      if (!use.empty() && !use[i]) continue;
      Eigen::Vector2d r;
      Matrix26d J;
      if (!ReprojectionResidual(pose, c[i].p_world, c[i].xy, sqrt_info, &r, &J, nullptr)) continue;
      const double w = HuberWeight(r.squaredNorm(), o.huber_sigmas);
      H += w * J.transpose() * J;
      g += w * J.transpose() * r;
      ++n;
      if (o.use_depth && c[i].depth_m > 0) {
        double rd;
        Matrix16d Jd;
        DepthResidual(pose, c[i].p_world, c[i].depth_m, 1.0 / o.depth_noise.Sigma(c[i].depth_m), &rd, &Jd);
        const double wd = HuberWeight(rd * rd, o.huber_sigmas);
        H += wd * Jd.transpose() * Jd;
        g += wd * Jd.transpose() * rd;
      }
    }
    if (n < 3) break;
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(H);
    if (ldlt.info() != Eigen::Success) break;
    const Vector6d dx = -ldlt.solve(g);
    if (!dx.allFinite()) break;
    pose = BoxPlus(pose, dx);
    if (dx.norm() < 1e-10) break;
  }
  return pose;
}

PoseEstimate EstimatePose(const std::vector<Correspondence>& c, const Rigid3d& guess, double focal_px, uint64_t seed,
                          const PoseEstimatorOptions& o) {
  PoseEstimate out;
  out.world_from_cam = guess;
  out.inliers.assign(c.size(), 0);
  if (static_cast<int>(c.size()) < 4) return out;
  const double thr_n = o.inlier_threshold_px / focal_px;

  std::vector<size_t> with_depth;
  std::vector<Eigen::Vector3d> p_cam(c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    if (c[i].depth_m > 0) {
      with_depth.push_back(i);
      p_cam[i] = c[i].depth_m * Eigen::Vector3d(c[i].xy.x(), c[i].xy.y(), 1.0);
    }
  }

  Rigid3d best_pose = guess;
  Scored best = Score(c, guess, thr_n, o, nullptr);
  std::mt19937_64 rng(seed);
  if (with_depth.size() >= 3) {
    std::uniform_int_distribution<size_t> pick(0, with_depth.size() - 1);
    int max_it = o.ransac_max_iterations;
    std::vector<Eigen::Vector3d> a(3), b(3);
    for (int it = 0; it < max_it; ++it) {
      size_t s[3];
      s[0] = with_depth[pick(rng)];
      do s[1] = with_depth[pick(rng)]; while (s[1] == s[0]);
      do s[2] = with_depth[pick(rng)]; while (s[2] == s[0] || s[2] == s[1]);
      for (int k = 0; k < 3; ++k) {
        a[k] = p_cam[s[k]];
        b[k] = c[s[k]].p_world;
      }
      // Reject samples whose pairwise distances disagree (rigid motion preserves them).
      bool consistent = true;
      for (int k = 0; k < 3 && consistent; ++k) {
        const int l = (k + 1) % 3;
        const double da = (a[k] - a[l]).norm(), db = (b[k] - b[l]).norm();
        const double tol = 0.02 + 0.03 * std::max(da, db);
        if (std::abs(da - db) > tol || da < 0.02) consistent = false;
      }
      if (!consistent) continue;
      Rigid3d hyp;
      if (!AlignPoints(a, b, &hyp)) continue;
      const Scored sc = Score(c, hyp, thr_n, o, nullptr);
      if (Better(sc, best)) {
        best = sc;
        best_pose = hyp;
        const double w = static_cast<double>(best.inliers) / static_cast<double>(c.size());
        const double denom = std::log(std::max(1e-12, 1.0 - w * w * w));
        if (denom < 0) {
          const double needed = std::log(1.0 - o.ransac_confidence) / denom;
          max_it = std::min(max_it, static_cast<int>(std::ceil(needed)) + 1);
        }
      }
    }
  }
  if (best.inliers < o.min_inliers) {
    // Too few depths (or depth outliers): P3P RANSAC on 2D only. OpenCV's RANSAC is deterministic.
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (const Correspondence& k : c) {
      obj.emplace_back(k.p_world.x(), k.p_world.y(), k.p_world.z());
      img.emplace_back(k.xy.x(), k.xy.y());
    }
    cv::Mat rvec, tvec;
    std::vector<int> idx;
    try {
      if (cv::solvePnPRansac(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec, false,
                             o.ransac_max_iterations, static_cast<float>(thr_n), static_cast<double>(o.ransac_confidence),
                             idx, cv::SOLVEPNP_AP3P)) {
        Eigen::Vector3d rv(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
        Eigen::Vector3d tv(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
        const Rigid3d cam_from_world(ExpSO3(rv), tv);
        const Rigid3d hyp = cam_from_world.Inverse();
        const Scored sc = Score(c, hyp, thr_n, o, nullptr);
        if (Better(sc, best)) {
          best = sc;
          best_pose = hyp;
        }
      }
    } catch (const cv::Exception&) {
      // degenerate input: keep the depth hypothesis
    }
  }
  if (best.inliers < 4) return out;

  std::vector<char> flags;
  Score(c, best_pose, thr_n, o, &flags);
  Rigid3d pose = RefinePose(c, flags, best_pose, focal_px, o);
  Scored final_score = Score(c, pose, thr_n, o, &flags);
  pose = RefinePose(c, flags, pose, focal_px, o);
  final_score = Score(c, pose, thr_n, o, &flags);

  out.world_from_cam = pose;
  out.inliers = flags;
  out.num_inliers = final_score.inliers;
  out.ok = final_score.inliers >= o.min_inliers;
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!flags[i]) continue;
    Eigen::Vector2d r;
    if (ReprojectionResidual(pose, c[i].p_world, c[i].xy, focal_px, &r)) {
      sum += r.squaredNorm();
      ++n;
    }
  }
  out.rms_reprojection_px = n > 0 ? std::sqrt(sum / n) : 0.0;
  return out;
}

}  // namespace semslam::vio
