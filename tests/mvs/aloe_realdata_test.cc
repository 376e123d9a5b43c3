// Two-view PatchMatch (libs/mvs, default options) on the Middlebury Aloe pair
// (../shared/data/middlebury_aloe), reduced 4x (4x4 box means: 320x277; the truth's disparity the
// mean of fully known 4x4 blocks / 4, unknown where any of the 16 is), against OpenCV StereoSGBM on the same images
// in the same test, scored by eval::ComputeDisparityMetrics on the truth's pixels. Skips (with the
// reason) without the shared data. No timing here (bench_mvs --aloe times both).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "semslam/eval/depth_metrics.h"
#include "semslam/io/image_io.h"
#include "semslam/mvs/consistency.h"
#include "semslam/mvs/patch_match.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;

constexpr int kAloeTestFactor = 4;
constexpr double kAloeTestFb = 100.0;  // focal (px) x baseline (m): depth = fB / disparity

// 4x4 box means; with known_only, 0 where any of the 16 values is <= 0.
Image<float> AloeTestReduce(const Image<float>& in, bool known_only) {
  const int w = in.width() / kAloeTestFactor, h = in.height() / kAloeTestFactor;
  Image<float> out(w, h, 1, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double sum = 0;
      bool all = true;
      for (int dy = 0; dy < kAloeTestFactor; ++dy)
        for (int dx = 0; dx < kAloeTestFactor; ++dx) {
          const float v = in.at(x * kAloeTestFactor + dx, y * kAloeTestFactor + dy);
          sum += v;
          all = all && v > 0;
        }
      out.at(x, y) = known_only && !all ? 0.0f : static_cast<float>(sum / (kAloeTestFactor * kAloeTestFactor));
    }
  return out;
}

Image<float> AloeTestDisparity(const DepthImage& depth) {
  Image<float> d(depth.width(), depth.height(), 1, 0.0f);
  for (size_t i = 0; i < depth.num_pixels(); ++i)
    if (depth.data()[i] > 0) d.data()[i] = static_cast<float>(kAloeTestFb / depth.data()[i]);
  return d;
}

TEST(AloeRealdata, PatchMatchHasFewerBadPixelsThanStereoSgbmOnTheTruthsPixels) {
  const fs::path dir = testing::SharedDataDir() / "middlebury_aloe";
  if (!fs::exists(dir / "aloeGT.png")) GTEST_SKIP() << "no " << (dir / "aloeGT.png") << " (shared data absent)";
  auto l = io::ReadColorImage(dir / "aloeL.jpg");
  auto r = io::ReadColorImage(dir / "aloeR.jpg");
  auto gt8 = io::ReadGrayImage(dir / "aloeGT.png");
  ASSERT_TRUE(l.ok() && r.ok() && gt8.ok());
  const Image<float> left = AloeTestReduce(mvs::GrayFloat(*l), false),
                    right = AloeTestReduce(mvs::GrayFloat(*r), false);
  Image<float> gt_full(gt8->width(), gt8->height(), 1, 0.0f);
  for (size_t i = 0; i < gt8->num_pixels(); ++i) gt_full.data()[i] = gt8->data()[i];
  Image<float> truth = AloeTestReduce(gt_full, true);
  float lo = 1e9f, hi = 0;
  for (size_t i = 0; i < truth.num_pixels(); ++i) {
    float& v = truth.data()[i];
    v /= kAloeTestFactor;
    if (v > 0) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  const int w = left.width(), h = left.height();
  ASSERT_EQ(w, 320);
  // The search range is the truth's (rounded outward), for both methods.
  const int d_lo = std::max(1, static_cast<int>(std::floor(lo)) - 1), d_hi = static_cast<int>(std::ceil(hi)) + 1;
  const Camera cam = Camera::Pinhole(w, h, 500.0, 500.0, 0.5 * (w - 1), 0.5 * (h - 1));
  const double baseline = kAloeTestFb / 500.0;
  const mvs::MvsImage ref{left, cam, Rigid3d::Identity()};
  const mvs::MvsImage src{right, cam, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(baseline, 0, 0))};
  auto pm = mvs::RunPatchMatch(ref, {src}, mvs::GlobalDomain(w, h, kAloeTestFb / d_hi, kAloeTestFb / d_lo),
                               mvs::PatchMatchOptions{});
  ASSERT_TRUE(pm.ok()) << pm.status().message();

  cv::Mat lm(h, w, CV_8U), rm(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      lm.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(255 * left.at(x, y)));
      rm.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(255 * right.at(x, y)));
    }
  const int num = ((d_hi - d_lo + 15) / 16) * 16;
  auto sgbm = cv::StereoSGBM::create(d_lo, num, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 1, cv::StereoSGBM::MODE_SGBM);
  cv::Mat disp;
  sgbm->compute(lm, rm, disp);
  Image<float> sg(w, h, 1, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double v = disp.at<int16_t>(y, x) / 16.0;
      if (v >= d_lo) sg.at(x, y) = static_cast<float>(v);
    }

  const auto ours = eval::ComputeDisparityMetrics(AloeTestDisparity(pm->depth), truth);
  const auto peer = eval::ComputeDisparityMetrics(sg, truth);
  ASSERT_TRUE(ours.ok() && peer.ok());
  ASSERT_GT(ours->gt_pixels, 50000u);
  // Every pixel gets an estimate; a missing SGBM estimate counts as bad (Middlebury's rule).
  EXPECT_DOUBLE_EQ(ours->density(), 1.0);
  EXPECT_LT(ours->bad_rate_all(0), peer->bad_rate_all(0));
  EXPECT_LT(ours->bad_rate_all(1), peer->bad_rate_all(1));
  // Real matches, not a flat guess: most pixels within 2 px (of disparities 10-53 px here).
  EXPECT_LT(ours->bad_rate_all(1), 0.5);
}

}  // namespace
}  // namespace semslam
