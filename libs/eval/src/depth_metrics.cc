#include "semslam/eval/depth_metrics.h"

#include <algorithm>
#include <cmath>

namespace semslam::eval {
namespace {

double DepthMetricRatio(double num, size_t den) { return den ? num / static_cast<double>(den) : 0.0; }

}  // namespace

double DepthMetrics::within_fraction() const { return DepthMetricRatio(static_cast<double>(within), evaluated_pixels); }
double DepthMetrics::outlier_rate() const { return DepthMetricRatio(static_cast<double>(outliers), evaluated_pixels); }
double DepthMetrics::rmse_m() const { return std::sqrt(DepthMetricRatio(sum_sq_m2, evaluated_pixels)); }
double DepthMetrics::mean_abs_m() const { return DepthMetricRatio(sum_abs_m, evaluated_pixels); }
double DepthMetrics::density() const { return DepthMetricRatio(static_cast<double>(evaluated_pixels), gt_pixels); }
double DepthMetrics::abs_rel() const { return DepthMetricRatio(sum_abs_rel, evaluated_pixels); }
double DepthMetrics::delta_1_25() const { return DepthMetricRatio(static_cast<double>(delta_ok), evaluated_pixels); }

Expected<DepthMetrics> ComputeDepthMetrics(const DepthImage& estimate, const DepthImage& truth,
                                           const DepthMetricsOptions& o) {
  if (estimate.width() != truth.width() || estimate.height() != truth.height() || estimate.channels() != 1 ||
      truth.channels() != 1)
    return InvalidArgument("depth metrics: estimate " + std::to_string(estimate.width()) + "x" +
                           std::to_string(estimate.height()) + " and truth " + std::to_string(truth.width()) + "x" +
                           std::to_string(truth.height()) + " must be single-channel images of one size");
  DepthMetrics m;
  for (size_t i = 0; i < truth.num_pixels(); ++i) {
    const double g = truth.data()[i], e = estimate.data()[i];
    if (!(g > o.min_gt_depth_m) || !std::isfinite(g) || (o.max_gt_depth_m > 0 && g > o.max_gt_depth_m)) continue;
    ++m.gt_pixels;
    if (!(e > 0) || !std::isfinite(e)) continue;
    ++m.evaluated_pixels;
    const double err = std::abs(e - g);
    m.within += err <= o.within_ratio * g ? 1 : 0;
    m.outliers += err > o.outlier_ratio * g ? 1 : 0;
    m.delta_ok += std::max(e / g, g / e) < 1.25 ? 1 : 0;
    m.sum_sq_m2 += err * err;
    m.sum_abs_m += err;
    m.sum_abs_rel += err / g;
  }
  return m;
}

DepthMetrics PoolDepthMetrics(const std::vector<DepthMetrics>& per_image) {
  DepthMetrics p;
  for (const DepthMetrics& m : per_image) {
    p.gt_pixels += m.gt_pixels;
    p.evaluated_pixels += m.evaluated_pixels;
    p.within += m.within;
    p.outliers += m.outliers;
    p.delta_ok += m.delta_ok;
    p.sum_sq_m2 += m.sum_sq_m2;
    p.sum_abs_m += m.sum_abs_m;
    p.sum_abs_rel += m.sum_abs_rel;
  }
  return p;
}

io::ResultTable DepthMetricsTable(const std::vector<std::string>& names, const std::vector<DepthMetrics>& per_image) {
  io::ResultTable t({"image", "within_1pct_%", "outlier_%", "rmse_m", "mean_abs_m", "density_%", "abs_rel",
                     "delta_1.25_%", "evaluated_pixels"});
  t.title = "Depth metrics";
  const auto row = [&](const std::string& name, const DepthMetrics& m) {
    (void)t.AddRow({name, 100.0 * m.within_fraction(), 100.0 * m.outlier_rate(), m.rmse_m(), m.mean_abs_m(),
                    100.0 * m.density(), m.abs_rel(), 100.0 * m.delta_1_25(),
                    static_cast<int64_t>(m.evaluated_pixels)});
  };
  for (size_t i = 0; i < per_image.size() && i < names.size(); ++i) row(names[i], per_image[i]);
  row("all", PoolDepthMetrics(per_image));
  return t;
}

Status DisparityMetricsOptions::Check() const {
  for (const double t : bad_thresholds_px)
    if (!std::isfinite(t) || t < 0)
      return InvalidArgument("disparity metrics: bad_thresholds_px must be finite and >= 0, got " +
                             std::to_string(t));
  return Status::Ok();
}

double DisparityMetrics::bad_rate(size_t i) const {
  return i < bad.size() ? DepthMetricRatio(static_cast<double>(bad[i]), evaluated_pixels) : 0.0;
}
double DisparityMetrics::bad_rate_all(size_t i) const {
  return i < bad.size() ? DepthMetricRatio(static_cast<double>(bad[i] + gt_pixels - evaluated_pixels), gt_pixels)
                        : 0.0;
}
double DisparityMetrics::density() const { return DepthMetricRatio(static_cast<double>(evaluated_pixels), gt_pixels); }
double DisparityMetrics::mean_abs_px() const { return DepthMetricRatio(sum_abs_px, evaluated_pixels); }
double DisparityMetrics::rmse_px() const { return std::sqrt(DepthMetricRatio(sum_sq_px2, evaluated_pixels)); }

Expected<DisparityMetrics> ComputeDisparityMetrics(const Image<float>& estimate, const Image<float>& truth,
                                                   const DisparityMetricsOptions& o) {
  SEMSLAM_RETURN_IF_ERROR(o.Check());
  if (estimate.width() != truth.width() || estimate.height() != truth.height() || estimate.channels() != 1 ||
      truth.channels() != 1)
    return InvalidArgument("disparity metrics: estimate " + std::to_string(estimate.width()) + "x" +
                           std::to_string(estimate.height()) + " and truth " + std::to_string(truth.width()) + "x" +
                           std::to_string(truth.height()) + " must be single-channel images of one size");
  DisparityMetrics m;
  m.thresholds_px = o.bad_thresholds_px;
  m.bad.assign(m.thresholds_px.size(), 0);
  for (size_t i = 0; i < truth.num_pixels(); ++i) {
    const double g = truth.data()[i], e = estimate.data()[i];
    if (!(g > 0) || !std::isfinite(g)) continue;
    ++m.gt_pixels;
    if (!(e > 0) || !std::isfinite(e)) continue;
    ++m.evaluated_pixels;
    const double err = std::abs(e - g);
    for (size_t t = 0; t < m.thresholds_px.size(); ++t) m.bad[t] += err > m.thresholds_px[t] ? 1 : 0;
    m.sum_abs_px += err;
    m.sum_sq_px2 += err * err;
  }
  return m;
}

}  // namespace semslam::eval
