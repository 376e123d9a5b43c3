#include "semslam/eval/depth_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace semslam::eval {
namespace {

// Truth 10 m everywhere except one invalid pixel; estimates chosen by hand:
//   (0,0) 10.05  err 0.05 (0.5 %: within, delta ok)
//   (1,0) 10.2   err 0.2  (2 %)
//   (2,0) 12.0   err 2.0  (20 %: outlier, delta ok: 1.2 < 1.25)
//   (0,1) 0      no estimate
//   (1,1) 7.0    err 3.0  (30 %: outlier, 10/7 = 1.43: delta fails)
//   (2,1) truth 0: not counted
TEST(DepthMetrics, MatchHandComputedValues) {
  DepthImage gt(3, 2, 1, 10.0f), est(3, 2, 1, 0.0f);
  gt.at(2, 1) = 0.0f;
  est.at(0, 0) = 10.05f;
  est.at(1, 0) = 10.2f;
  est.at(2, 0) = 12.0f;
  est.at(1, 1) = 7.0f;
  est.at(2, 1) = 5.0f;
  auto m = ComputeDepthMetrics(est, gt);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->gt_pixels, 5u);
  EXPECT_EQ(m->evaluated_pixels, 4u);
  EXPECT_DOUBLE_EQ(m->within_fraction(), 0.25);
  EXPECT_DOUBLE_EQ(m->outlier_rate(), 0.5);
  EXPECT_DOUBLE_EQ(m->density(), 0.8);
  EXPECT_DOUBLE_EQ(m->delta_1_25(), 0.75);
  const double e0 = 10.05f - 10.0, e1 = 10.2f - 10.0;
  EXPECT_NEAR(m->mean_abs_m(), (e0 + e1 + 2.0 + 3.0) / 4.0, 1e-12);
  EXPECT_NEAR(m->rmse_m(), std::sqrt((e0 * e0 + e1 * e1 + 4.0 + 9.0) / 4.0), 1e-12);
  EXPECT_NEAR(m->abs_rel(), (e0 + e1 + 2.0 + 3.0) / 40.0, 1e-12);

  DepthMetricsOptions strict;
  strict.outlier_ratio = 0.25;
  EXPECT_DOUBLE_EQ(ComputeDepthMetrics(est, gt, strict)->outlier_rate(), 0.25);
}

TEST(DepthMetrics, PoolsPixelsAndWritesATable) {
  DepthImage gt(2, 1, 1, 4.0f), a(2, 1, 1, 4.0f), b(2, 1, 1, 0.0f);
  b.at(0, 0) = 5.0f;  // 25 % error, outlier
  const DepthMetrics ma = *ComputeDepthMetrics(a, gt), mb = *ComputeDepthMetrics(b, gt);
  const DepthMetrics p = PoolDepthMetrics({ma, mb});
  EXPECT_EQ(p.gt_pixels, 4u);
  EXPECT_EQ(p.evaluated_pixels, 3u);
  EXPECT_DOUBLE_EQ(p.within_fraction(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.density(), 0.75);
  EXPECT_NEAR(p.rmse_m(), std::sqrt(1.0 / 3.0), 1e-12);
  const io::ResultTable t = DepthMetricsTable({"a", "b"}, {ma, mb});
  ASSERT_EQ(t.rows().size(), 3u);
  EXPECT_EQ(std::get<std::string>(t.rows()[2][0]), "all");
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows()[2][5]), 75.0);
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows()[1][2]), 100.0);
}

TEST(DepthMetrics, RejectsSizeMismatch) {
  EXPECT_EQ(ComputeDepthMetrics(DepthImage(2, 2), DepthImage(3, 2)).status().code(), StatusCode::kInvalidArgument);
}

// Truth disparity 20 px except one unknown pixel; estimates by hand:
//   (0,0) 20.5 err 0.5 (good at 1 and 2 px)   (1,0) 21.5 err 1.5 (bad at 1, good at 2)
//   (2,0) 17.0 err 3.0 (bad at both)          (0,1) 0 no estimate (bad in bad_rate_all only)
//   (1,1) 20.0 exact                          (2,1) truth 0: not counted
TEST(DisparityMetrics, BadPixelRatesMatchHandComputedValues) {
  Image<float> gt(3, 2, 1, 20.0f), est(3, 2, 1, 0.0f);
  gt.at(2, 1) = 0.0f;
  est.at(0, 0) = 20.5f;
  est.at(1, 0) = 21.5f;
  est.at(2, 0) = 17.0f;
  est.at(1, 1) = 20.0f;
  est.at(2, 1) = 3.0f;
  auto m = ComputeDisparityMetrics(est, gt);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->gt_pixels, 5u);
  EXPECT_EQ(m->evaluated_pixels, 4u);
  ASSERT_EQ(m->bad.size(), 2u);
  EXPECT_EQ(m->bad[0], 2u);
  EXPECT_EQ(m->bad[1], 1u);
  EXPECT_DOUBLE_EQ(m->bad_rate(0), 0.5);
  EXPECT_DOUBLE_EQ(m->bad_rate(1), 0.25);
  EXPECT_DOUBLE_EQ(m->bad_rate_all(0), 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(m->bad_rate_all(1), 2.0 / 5.0);
  EXPECT_DOUBLE_EQ(m->bad_rate(2), 0.0);
  EXPECT_DOUBLE_EQ(m->density(), 0.8);
  EXPECT_DOUBLE_EQ(m->mean_abs_px(), (0.5 + 1.5 + 3.0) / 4.0);
  EXPECT_DOUBLE_EQ(m->rmse_px(), std::sqrt((0.25 + 2.25 + 9.0) / 4.0));

  DisparityMetricsOptions half;
  half.bad_thresholds_px = {0.5};
  EXPECT_EQ(ComputeDisparityMetrics(est, gt, half)->bad[0], 2u);  // 0.5 is not > 0.5
}

TEST(DisparityMetrics, RejectsSizeMismatchAndBadThresholds) {
  EXPECT_EQ(ComputeDisparityMetrics(Image<float>(2, 2, 1), Image<float>(3, 2, 1)).status().code(),
            StatusCode::kInvalidArgument);
  DisparityMetricsOptions o;
  o.bad_thresholds_px = {1.0, -1.0};
  EXPECT_EQ(ComputeDisparityMetrics(Image<float>(2, 2, 1), Image<float>(2, 2, 1), o).status().code(),
            StatusCode::kInvalidArgument);
  o.bad_thresholds_px = {std::nan("")};
  EXPECT_FALSE(o.Check().ok());
}

}  // namespace
}  // namespace semslam::eval
