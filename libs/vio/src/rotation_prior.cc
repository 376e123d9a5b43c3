#include "rotation_prior.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "semslam/core/so3.h"

namespace semslam::vio::internal {
namespace {

// Bilinear sample of a CV_32F image; false outside [0, w-1) x [0, h-1).
bool RotationPriorSample(const cv::Mat& img, double u, double v, double* value) {
  if (!(u >= 0 && v >= 0 && u < img.cols - 1 && v < img.rows - 1)) return false;
  const int x = static_cast<int>(u), y = static_cast<int>(v);
  const double a = u - x, b = v - y;
  const float* r0 = img.ptr<float>(y) + x;
  const float* r1 = img.ptr<float>(y + 1) + x;
  *value = (1 - b) * ((1 - a) * r0[0] + a * r0[1]) + b * ((1 - a) * r1[0] + a * r1[1]);
  return true;
}

// Weighted normal equations of one Gauss-Newton step with a brightness offset eliminated.
struct RotationPriorSystem {
  double sw = 0, swr = 0, swrr = 0;
  Eigen::Vector3d swj = Eigen::Vector3d::Zero(), swjr = Eigen::Vector3d::Zero();
  Eigen::Matrix3d swjj = Eigen::Matrix3d::Zero();
  int valid = 0, total = 0;
  void Add(const Eigen::Vector3d& j, double r, double w) {
    sw += w;
    swr += w * r;
    swrr += w * r * r;
    swj += w * j;
    swjr += w * j * r;
    swjj += w * j * j.transpose();
    ++valid;
  }
  // Weighted mean squared residual after removing the offset.
  double Cost() const { return sw > 0 ? (swrr - swr * swr / sw) / sw : 1e30; }
  double Overlap() const { return total > 0 ? static_cast<double>(valid) / total : 0; }
};

// Accumulates the system of template `t` (previous frame) against `img` (current) at rotation R;
// with `jacobian` false only the cost terms are meaningful.
RotationPriorSystem RotationPriorAccumulate(const RotationPriorImage& t, const RotationPriorImage& img, int lvl,
                                            const Eigen::Matrix3d& R, double huber) {
  const cv::Mat& T = t.level[lvl];
  const cv::Mat& I = img.level[lvl];
  const double fx = t.fx[lvl], fy = t.fy[lvl], cx = t.cx[lvl], cy = t.cy[lvl];
  RotationPriorSystem s;
  // The brightness offset of the previous iterate is not known inside one pass: residuals are
  // robustified around the median-free mean of a first pass (cheap at this size).
  double offset = 0;
  for (int pass = 0; pass < 2; ++pass) {
    RotationPriorSystem cur;
    for (int v = 1; v + 1 < T.rows; ++v) {
      const float* tr = T.ptr<float>(v);
      for (int u = 1; u + 1 < T.cols; ++u) {
        ++cur.total;
        const double x = (u - cx) / fx, y = (v - cy) / fy;
        const Eigen::Vector3d ray = R * Eigen::Vector3d(x, y, 1.0);
        if (ray.z() <= 1e-6) continue;
        const double uc = fx * ray.x() / ray.z() + cx, vc = fy * ray.y() / ray.z() + cy;
        double value;
        if (!RotationPriorSample(I, uc, vc, &value)) continue;
        const double r = value - tr[u];
        const double gx = 0.5 * (tr[u + 1] - tr[u - 1]), gy = 0.5 * (T.ptr<float>(v + 1)[u] - T.ptr<float>(v - 1)[u]);
        // d(pixel)/d(omega) of the rotation homography at the identity (x' = x + omega x ray).
        const Eigen::Vector3d j = gx * fx * Eigen::Vector3d(-x * y, 1 + x * x, -y) +
                                  gy * fy * Eigen::Vector3d(-(1 + y * y), x * y, x);
        const double e = std::abs(r - offset);
        const double w = pass == 0 || e <= huber ? 1.0 : huber / e;
        cur.Add(j, r, w);
      }
    }
    s = cur;
    if (s.sw <= 0) break;
    offset = s.swr / s.sw;
  }
  return s;
}

}  // namespace

RotationPriorImage MakeRotationPriorImage(const cv::Mat& gray, const Camera& camera, const RotationPriorOptions& o) {
  RotationPriorImage out;
  if (gray.empty() || o.width_px < 16) return out;
  const double s = std::min(1.0, static_cast<double>(o.width_px) / gray.cols);
  cv::Mat small;
  const cv::Size size(std::max(8, static_cast<int>(std::lround(gray.cols * s))),
                      std::max(6, static_cast<int>(std::lround(gray.rows * s))));
  cv::resize(gray, small, size, 0, 0, cv::INTER_AREA);
  small.convertTo(small, CV_32F);
  // Blurred so that the coarse levels' linearization reaches a few small-image pixels (PTAM blurs
  // its 40 x 30 image likewise); pyrDown adds its own 5 x 5 Gaussian per level.
  cv::GaussianBlur(small, out.level[0], cv::Size(0, 0), 1.0);
  for (int l = 1; l < kRotationPriorLevels; ++l) cv::pyrDown(out.level[l - 1], out.level[l]);
  const double sx = static_cast<double>(size.width) / gray.cols, sy = static_cast<double>(size.height) / gray.rows;
  for (int l = 0; l < kRotationPriorLevels; ++l) {
    // Area resize maps pixel centres (u + 0.5) s - 0.5; pyrDown takes every second pixel.
    const double k = std::ldexp(1.0, -l);
    out.fx[l] = camera.fx * sx * k;
    out.fy[l] = camera.fy * sy * k;
    out.cx[l] = ((camera.cx + 0.5) * sx - 0.5) * k;
    out.cy[l] = ((camera.cy + 0.5) * sy - 0.5) * k;
  }
  return out;
}

std::optional<RotationPriorResult> AlignRotation(const RotationPriorImage& prev, const RotationPriorImage& cur,
                                                 const std::vector<Eigen::Matrix3d>& guesses,
                                                 const RotationPriorOptions& o) {
  if (prev.empty() || cur.empty() || guesses.empty() || prev.level[0].size() != cur.level[0].size())
    return std::nullopt;
  // Start from the guess that fits best at the coarse level.
  Eigen::Matrix3d R = guesses.front();
  double best_guess_cost = 1e30;
  for (const Eigen::Matrix3d& g : guesses) {
    const RotationPriorSystem s = RotationPriorAccumulate(prev, cur, kRotationPriorLevels - 1, g, o.huber_gray);
    if (s.Overlap() >= o.min_overlap && s.Cost() < best_guess_cost) {
      best_guess_cost = s.Cost();
      R = g;
    }
  }
  if (best_guess_cost >= 1e30) return std::nullopt;
  const double start_cost = RotationPriorAccumulate(prev, cur, 0, R, o.huber_gray).Cost();
  for (int lvl = kRotationPriorLevels - 1; lvl >= 0; --lvl) {
    for (int it = 0; it < o.max_iterations; ++it) {
      const RotationPriorSystem s = RotationPriorAccumulate(prev, cur, lvl, R, o.huber_gray);
      if (s.Overlap() < o.min_overlap || s.sw <= 0) return std::nullopt;
      const Eigen::Matrix3d H = s.swjj - s.swj * s.swj.transpose() / s.sw;
      const Eigen::Vector3d g = s.swjr - s.swj * (s.swr / s.sw);
      const Eigen::Vector3d delta = H.ldlt().solve(g);
      if (!delta.allFinite()) return std::nullopt;
      R = R * ExpSO3(-delta).toRotationMatrix();
      if (delta.norm() < 1e-5) break;
    }
  }
  const RotationPriorSystem fin = RotationPriorAccumulate(prev, cur, 0, R, o.huber_gray);
  if (fin.Overlap() < o.min_overlap || !(fin.Cost() <= start_cost)) return std::nullopt;
  RotationPriorResult res;
  res.cur_from_prev = R;
  res.rms_gray = std::sqrt(std::max(0.0, fin.Cost()));
  res.overlap = fin.Overlap();
  return res;
}

}  // namespace semslam::vio::internal
