// bench_mvs --aloe DIR (../shared/data/middlebury_aloe: aloeL.jpg, aloeR.jpg, aloeGT.png, the 8-bit
// ground-truth disparity of the left view in pixels, 0 = unknown).
//   Cameras: one pinhole K (Middlebury 2006 full size: f = 3740 px, baseline 160 mm; the disparity
//   metrics do not depend on them), the right camera shifted by the baseline along x, so that a
//   depth z is the disparity f B / z. The disparity search range is the truth's [min, max]
//   (rounded outward), as Middlebury's calib files give ndisp: StereoSGBM gets minDisparity and
//   numDisparities (rounded up to 16), PatchMatch the depth range f B / d_max .. f B / d_min.
//   Both methods get the same grey images (8-bit for SGBM, [0, 1] for PatchMatch).
//   Methods, each timed (median wall and process CPU seconds of --reps runs):
//     PatchMatch (defaults of mvs::PatchMatchOptions, one source view), every pixel;
//     the same, cost <= 0.5 (mvs_depth's --max_cost);
//     left-right: PatchMatch also with the right image as reference, both cost-limited, the left
//       map kept where the right one agrees (mvs::FilterGeometricConsistency, mvs_depth's
//       defaults: 1 px, 1 %); its time is both runs and the filter;
//     StereoSGBM MODE_HH4 and MODE_SGBM (block 5, P1 8*25, P2 32*25, disp12MaxDiff 1, uniqueness
//       10, speckle window 100 range 1: the parameters of the synthetic speed section).
//   Scores: eval::ComputeDisparityMetrics on the truth's valid pixels, bad > 1 px and > 2 px over
//   the evaluated pixels and over all truth pixels (missing = bad), density, mean error.
#include "bench_mvs_aloe.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "semslam/core/timer.h"
#include "semslam/eval/depth_metrics.h"
#include "semslam/io/image_io.h"
#include "semslam/mvs/consistency.h"
#include "semslam/mvs/patch_match.h"

namespace semslam::bench {
namespace {

constexpr double kAloeFocalPx = 3740.0;
constexpr double kAloeBaselineM = 0.160;


double AloeMedian(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct AloeTiming {
  double wall_s = 0, cpu_s = 0;
};

// Runs `fn` reps times; the median wall and CPU seconds.
template <typename Fn>
AloeTiming AloeTime(int reps, Fn&& fn) {
  std::vector<double> wall, cpu;
  for (int i = 0; i < reps; ++i) {
    const double c0 = ProcessCpuSeconds();
    Stopwatch sw;
    fn();
    wall.push_back(sw.ElapsedSeconds());
    cpu.push_back(ProcessCpuSeconds() - c0);
  }
  return {AloeMedian(wall), AloeMedian(cpu)};
}

Image<float> AloeDisparityFromDepth(const DepthImage& depth) {
  Image<float> d(depth.width(), depth.height(), 1, 0.0f);
  for (size_t i = 0; i < depth.num_pixels(); ++i)
    if (depth.data()[i] > 0) d.data()[i] = static_cast<float>(kAloeFocalPx * kAloeBaselineM / depth.data()[i]);
  return d;
}

cv::Mat AloeToMat(const Image<float>& gray) {
  cv::Mat m(gray.height(), gray.width(), CV_8U);
  for (int y = 0; y < gray.height(); ++y)
    for (int x = 0; x < gray.width(); ++x)
      m.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(255 * std::clamp(gray.at(x, y), 0.0f, 1.0f)));
  return m;
}

Image<float> AloeSgbm(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp, int mode) {
  auto sgbm = cv::StereoSGBM::create(min_disp, num_disp, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 1, mode);
  cv::Mat disp;
  sgbm->compute(left, right, disp);
  Image<float> d(left.cols, left.rows, 1, 0.0f);
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x) {
      const double v = disp.at<int16_t>(y, x) / 16.0;
      if (v >= min_disp && v > 0) d.at(x, y) = static_cast<float>(v);
    }
  return d;
}

void AloeRow(const char* name, const AloeTiming& t, const AloeTiming& peer, const eval::DisparityMetrics& m) {
  std::printf("| %-40s | %6.2f | %6.2f | %5.2fx | %6.2f | %6.2f | %6.2f | %6.2f | %6.2f | %5.2f |\n", name, t.wall_s,
              t.cpu_s, t.wall_s / peer.wall_s, 100 * m.bad_rate(0), 100 * m.bad_rate(1), 100 * m.bad_rate_all(0),
              100 * m.bad_rate_all(1), 100 * m.density(), m.mean_abs_px());
}

struct AloeInput {
  mvs::MvsImage left, right;
  Image<float> truth;
  int d_lo = 0, d_hi = 0;
};

Expected<AloeInput> ReadAloe(const std::string& dir) {
  SEMSLAM_ASSIGN_OR_RETURN(const ColorImage l, io::ReadColorImage(dir + "/aloeL.jpg"));
  SEMSLAM_ASSIGN_OR_RETURN(const ColorImage r, io::ReadColorImage(dir + "/aloeR.jpg"));
  SEMSLAM_ASSIGN_OR_RETURN(const GrayImage gt, io::ReadGrayImage(dir + "/aloeGT.png"));
  if (l.width() != r.width() || l.height() != r.height() || l.width() != gt.width() || l.height() != gt.height())
    return InvalidArgument(dir + ": aloeL.jpg, aloeR.jpg and aloeGT.png differ in size");
  AloeInput in;
  const Camera cam = Camera::Pinhole(l.width(), l.height(), kAloeFocalPx, kAloeFocalPx, 0.5 * (l.width() - 1),
                                     0.5 * (l.height() - 1));
  in.left = {mvs::GrayFloat(l), cam, Rigid3d::Identity()};
  in.right = {mvs::GrayFloat(r), cam, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(kAloeBaselineM, 0, 0))};
  in.truth = Image<float>(gt.width(), gt.height(), 1, 0.0f);
  int lo = 256, hi = 0;
  for (size_t i = 0; i < gt.num_pixels(); ++i) {
    const int v = gt.data()[i];
    in.truth.data()[i] = static_cast<float>(v);
    if (v > 0) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (hi == 0) return InvalidArgument(dir + "/aloeGT.png: no valid disparity");
  in.d_lo = std::max(1, lo - 1);
  in.d_hi = hi + 1;
  return in;
}

}  // namespace

int RunAloeSection(const std::string& dir, int reps) {
  const Expected<AloeInput> read = ReadAloe(dir);
  if (!read.ok()) {
    std::fprintf(stderr, "bench_mvs: %s\n", read.status().message().c_str());
    return 2;
  }
  const AloeInput& in = *read;
  const int w = in.left.gray.width(), h = in.left.gray.height();
  const double fb = kAloeFocalPx * kAloeBaselineM;
  const mvs::DepthDomain dom = mvs::GlobalDomain(w, h, fb / in.d_hi, fb / in.d_lo);
  const mvs::PatchMatchOptions pm_opt;
  const mvs::ConsistencyOptions filter;

  mvs::PatchMatchResult left, right;
  const AloeTiming t_pm = AloeTime(reps, [&] { left = mvs::RunPatchMatch(in.left, {in.right}, dom, pm_opt).value(); });
  DepthImage lr_depth;
  const AloeTiming t_lr = AloeTime(reps, [&] {
    const mvs::PatchMatchResult l = mvs::RunPatchMatch(in.left, {in.right}, dom, pm_opt).value();
    right = mvs::RunPatchMatch(in.right, {in.left}, dom, pm_opt).value();
    const mvs::PosedDepth lp{mvs::ApplyCostLimit(l.depth, l.cost, filter.max_cost), in.left.camera,
                             in.left.world_from_cam};
    const mvs::PosedDepth rp{mvs::ApplyCostLimit(right.depth, right.cost, filter.max_cost), in.right.camera,
                             in.right.world_from_cam};
    lr_depth = mvs::FilterGeometricConsistency(lp, {rp}, filter);
  });
  const cv::Mat lm = AloeToMat(in.left.gray), rm = AloeToMat(in.right.gray);
  const int num_disp = ((in.d_hi - in.d_lo + 15) / 16) * 16;
  Image<float> hh4, sgbm;
  const AloeTiming t_hh4 =
      AloeTime(reps, [&] { hh4 = AloeSgbm(lm, rm, in.d_lo, num_disp, cv::StereoSGBM::MODE_HH4); });
  const AloeTiming t_sgbm =
      AloeTime(reps, [&] { sgbm = AloeSgbm(lm, rm, in.d_lo, num_disp, cv::StereoSGBM::MODE_SGBM); });

  const auto score = [&](const Image<float>& disp) { return eval::ComputeDisparityMetrics(disp, in.truth).value(); };
  std::printf("## Middlebury Aloe %dx%d, two views, disparity %d-%d px (truth's range; SGBM numDisparities %d), "
              "median of %d runs\n\n",
              w, h, in.d_lo, in.d_hi, num_disp, reps);
  std::printf("| method | wall s | CPU s | wall vs HH4 | bad>1 %% | bad>2 %% | bad>1 all %% | bad>2 all %% | "
              "dens %% | mean px |\n|---|---|---|---|---|---|---|---|---|---|\n");
  AloeRow("mvs PatchMatch (every pixel)", t_pm, t_hh4, score(AloeDisparityFromDepth(left.depth)));
  AloeRow("mvs PatchMatch, cost <= 0.5", t_pm, t_hh4,
          score(AloeDisparityFromDepth(mvs::ApplyCostLimit(left.depth, left.cost, filter.max_cost))));
  AloeRow("mvs PatchMatch, left-right consistent", t_lr, t_hh4, score(AloeDisparityFromDepth(lr_depth)));
  AloeRow("OpenCV StereoSGBM MODE_HH4", t_hh4, t_hh4, score(hh4));
  AloeRow("OpenCV StereoSGBM MODE_SGBM", t_sgbm, t_hh4, score(sgbm));
  std::printf("\n(bad>t: |d - d_gt| > t px over the evaluated pixels; 'all': over the truth's pixels, a "
              "missing estimate counted as bad; CPU s: process CPU time, all threads)\n");
  return 0;
}

}  // namespace semslam::bench
