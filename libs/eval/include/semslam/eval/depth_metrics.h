// Depth-map metrics against a ground-truth depth map (z-depth in metres, 0 = invalid): 004's
// error rate within 1 % of the true depth, outlier rate, RMSE, mean error and density, plus the
// single-image depth metrics AbsRel and delta < 1.25. Per image and pooled over images.
//   evaluated pixels   both the estimate and the truth are > 0 (the accuracy metrics use these)
//   within_fraction    |e - g| <= within_ratio * g                    (004: 1 %)
//   outlier_rate       |e - g| >  outlier_ratio * g                   (default 10 %: 004 gives no
//                      threshold; an error ten times the accuracy band)
//   rmse_m, mean_abs_m sqrt(mean (e - g)^2), mean |e - g|
//   density            evaluated pixels / pixels with truth            (004's density rate)
//   abs_rel            mean |e - g| / g
//   delta_1_25         fraction with max(e / g, g / e) < 1.25
// Two-view stereo (disparity in pixels, 0 = invalid; Middlebury's bad-pixel rates):
//   gt pixels          truth > 0 and finite; evaluated: the estimate is > 0 and finite there too
//   bad(t)             evaluated pixels with |e - g| > t px (one count per threshold)
//   bad_rate(i)        bad / evaluated pixels (the accuracy of what the method returned)
//   bad_rate_all(i)    (bad + gt pixels without an estimate) / gt pixels (a missing estimate
//                      counts as bad, as Middlebury scores sparse results)
//   density, mean_abs_px, rmse_px over the evaluated pixels
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "semslam/core/image.h"
#include "semslam/core/status.h"
#include "semslam/io/table.h"

namespace semslam::eval {

struct DepthMetricsOptions {
  double within_ratio = 0.01;
  double outlier_ratio = 0.1;
  double min_gt_depth_m = 0.0;   // truth at or below this is invalid
  double max_gt_depth_m = 0.0;   // 0: no upper limit
};

// Sums over pixels (so images pool exactly) and the metrics derived from them.
struct DepthMetrics {
  size_t gt_pixels = 0;
  size_t evaluated_pixels = 0;
  size_t within = 0, outliers = 0, delta_ok = 0;
  double sum_sq_m2 = 0, sum_abs_m = 0, sum_abs_rel = 0;

  double within_fraction() const;
  double outlier_rate() const;
  double rmse_m() const;
  double mean_abs_m() const;
  double density() const;
  double abs_rel() const;
  double delta_1_25() const;
};

// Fails (kInvalidArgument) when the images differ in size or are not single-channel.
Expected<DepthMetrics> ComputeDepthMetrics(const DepthImage& estimate, const DepthImage& truth,
                                           const DepthMetricsOptions& options = {});
// Pooled: the sums added (pixel-weighted, not a mean of per-image fractions).
DepthMetrics PoolDepthMetrics(const std::vector<DepthMetrics>& per_image);

// Table: image, within_1pct_%, outlier_%, rmse_m, mean_abs_m, density_%, abs_rel, delta_1.25_%,
// evaluated_pixels; one row per image and a last row "all" with the pooled metrics.
io::ResultTable DepthMetricsTable(const std::vector<std::string>& names, const std::vector<DepthMetrics>& per_image);

struct DisparityMetricsOptions {
  std::vector<double> bad_thresholds_px = {1.0, 2.0};  // each finite and >= 0
  Status Check() const;
};

struct DisparityMetrics {
  std::vector<double> thresholds_px;  // the options' thresholds, in order
  std::vector<size_t> bad;            // per threshold
  size_t gt_pixels = 0;
  size_t evaluated_pixels = 0;
  double sum_abs_px = 0, sum_sq_px2 = 0;

  double bad_rate(size_t i) const;      // 0 for an index past the thresholds or no evaluated pixel
  double bad_rate_all(size_t i) const;  // 0 for an index past the thresholds or no gt pixel
  double density() const;
  double mean_abs_px() const;
  double rmse_px() const;
};

// Fails (kInvalidArgument) when the images differ in size or are not single-channel, or a
// threshold is negative or not finite.
Expected<DisparityMetrics> ComputeDisparityMetrics(const Image<float>& estimate, const Image<float>& truth,
                                                   const DisparityMetricsOptions& options = {});

}  // namespace semslam::eval
