// vio_frontend_benchmark [DATASET] [FRAMES] [PASSES] [fast] [key=value...]
// Median front-end ms per frame (tracking + detection + feature depth) for FAST + KLT against
// Shi-Tomasi + KLT (the VINS-Mono front-end) on the same decoded frames, and the whole
// odometry per frame (front-end + PnP + back-end). Default input: 7-Scenes RedKitchen 640x480.
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <vector>

#include <opencv2/core.hpp>

#include "semslam/core/memory.h"
#include "semslam/core/timer.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/vio/feature_depth.h"
#include "semslam/vio/feature_tracker.h"
#include "semslam/vio/odometry.h"

using namespace semslam;

// CPU time of the whole process in ms (all threads; OpenCV is pinned to one thread below so this
// is the one-core figure): on a shared, loaded machine wall time mostly measures waiting, so the
// benchmark reports both.
static double CpuMs() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

struct Times {
  std::vector<double> wall, cpu, pyramid, klt, mask, detect, depth;
  double retracked = 0;  // mean features per frame tracked again through the full pyramid
};

static void PrintStages(const char* name, const Times& t) {
  std::printf(
      "  %s stages, median ms: pyramid %.3f  KLT+check %.3f  mask %.3f  detect %.3f  depth %.3f"
      "  (%.1f features/frame re-tracked)\n",
      name, Median(t.pyramid), Median(t.klt), Median(t.mask), Median(t.detect), Median(t.depth), t.retracked);
}

// Tracker option overrides from the command line (key=value), for parameter studies.
static bool SetOption(const std::string& kv, vio::FeatureTrackerOptions* o) {
  const size_t eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string k = kv.substr(0, eq);
  const double v = std::atof(kv.c_str() + eq + 1);
  if (k == "klt_window_px")
    o->klt_window_px = static_cast<int>(v);
  else if (k == "klt_pyramid_levels")
    o->klt_pyramid_levels = static_cast<int>(v);
  else if (k == "klt_max_iterations")
    o->klt_max_iterations = static_cast<int>(v);
  else if (k == "fb_max_error_px")
    o->fb_max_error_px = v;
  else if (k == "fb_pyramid_levels")
    o->fb_pyramid_levels = static_cast<int>(v);
  else if (k == "klt_predict_flow")
    o->klt_predict_flow = v != 0;
  else if (k == "klt_predicted_levels")
    o->klt_predicted_levels = static_cast<int>(v);
  else if (k == "max_features")
    o->max_features = static_cast<int>(v);
  else if (k == "fast_threshold")
    o->fast_threshold = static_cast<int>(v);
  else if (k == "fast_surplus_factor")
    o->fast_surplus_factor = v;
  else if (k == "fast_max_threshold")
    o->fast_max_threshold = static_cast<int>(v);
  else if (k == "detect_below_fraction")
    o->detect_below_fraction = v;
  else if (k == "min_distance_px")
    o->min_distance_px = static_cast<int>(v);
  else
    return false;
  return true;
}

// One pass of a front-end over the sequence; per-frame times.
static Times FrontEndPass(const vio::FeatureTrackerOptions& base, vio::DetectorType type, const Camera& cam,
                          const std::vector<GrayImage>& gray, const std::vector<DepthImage>& depth,
                          double* mean_features) {
  vio::FeatureTrackerOptions o = base;
  o.detector = type;
  vio::FeatureTracker tracker(o, cam);
  vio::FeatureDepthOptions d;
  Times ms;
  double features = 0;
  for (size_t i = 0; i < gray.size(); ++i) {
    Stopwatch w;
    const double c0 = CpuMs();
    const auto& f = tracker.Track(gray[i]);
    Stopwatch wd;
    int valid = 0;
    for (const auto& x : f) valid += vio::SampleFeatureDepth(depth[i], x.uv, d).has_value() ? 1 : 0;
    ms.depth.push_back(wd.ElapsedMs());
    const vio::TrackStats& st = tracker.last_stats();
    ms.pyramid.push_back(st.pyramid_ms);
    ms.klt.push_back(st.klt_ms);
    ms.mask.push_back(st.mask_ms);
    ms.detect.push_back(st.detect_ms);
    ms.retracked += st.klt_retracked;
    ms.wall.push_back(w.ElapsedMs());
    ms.cpu.push_back(CpuMs() - c0);
    features += static_cast<double>(f.size()) + 0 * valid;
  }
  *mean_features = features / std::max<size_t>(1, gray.size());
  ms.retracked /= static_cast<double>(std::max<size_t>(1, gray.size()));
  return ms;
}

// Per-frame minimum and per-frame median over passes (the tracker is deterministic, so every pass
// does the same work): the minimum removes the frames where another job took the core or the
// cache; the median over passes is the project's usual statistic. Both are then reduced by the
// median (and mean) over frames.
struct Passes {
  std::vector<Times> runs;
  Times Reduce(bool minimum) const {
    Times out;
    if (runs.empty()) return out;
    auto reduce = [&](std::vector<double> Times::*field) {
      const size_t n = (runs[0].*field).size();
      std::vector<double> r(n);
      for (size_t i = 0; i < n; ++i) {
        std::vector<double> v;
        for (const Times& t : runs) v.push_back((t.*field)[i]);
        r[i] = minimum ? *std::min_element(v.begin(), v.end()) : Median(v);
      }
      out.*field = r;
    };
    reduce(&Times::wall);
    reduce(&Times::cpu);
    reduce(&Times::pyramid);
    reduce(&Times::klt);
    reduce(&Times::mask);
    reduce(&Times::detect);
    reduce(&Times::depth);
    out.retracked = runs.back().retracked;
    return out;
  }
};

static double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}

int main(int argc, char** argv) {
  semslam::RetainFreedHeapMemory();
  const std::string path = argc > 1 ? argv[1] : SEMSLAM_BENCH_DEFAULT_DATA;
  const size_t frames = argc > 2 ? static_cast<size_t>(std::atoi(argv[2])) : 600;
  const int passes = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
  bool only_fast = false;  // "fast": FAST front-end only (for profiling and parameter studies)
  vio::FeatureTrackerOptions tracker_options;
  int kf_interval = vio::KeyframeOptions().min_parallax_interval_frames;  // "kf_interval=N"
  for (int a = 4; a < argc; ++a) {
    if (std::string(argv[a]).rfind("kf_interval=", 0) == 0) {
      kf_interval = std::max(1, std::atoi(argv[a] + 12));
      continue;
    }
    if (std::string(argv[a]) == "fast") {
      only_fast = true;
      continue;
    }
    if (!SetOption(argv[a], &tracker_options)) {
      std::fprintf(stderr, "vio_frontend_benchmark: unknown option override '%s'\n", argv[a]);
      return 2;
    }
  }
  cv::setNumThreads(1);  // one-core figures: no OpenCV worker threads
  auto source = datasets::OpenDataset(path);
  if (!source.ok()) {
    std::fprintf(stderr, "vio_frontend_benchmark: %s\n", source.status().ToString().c_str());
    return 2;
  }
  const Camera cam = (*source)->camera();
  std::vector<GrayImage> gray;
  std::vector<DepthImage> depth;
  datasets::ReadOptions ro;
  ro.gray = true;
  ro.imu = false;
  for (size_t i = 0; i < std::min(frames, (*source)->size()); ++i) {
    auto f = (*source)->Read(i, ro);
    if (!f.ok()) {
      std::fprintf(stderr, "%s\n", f.status().ToString().c_str());
      return 2;
    }
    gray.push_back(f->gray.empty() ? ToGray(f->color) : f->gray);
    depth.push_back(f->depth);
  }
  std::printf("input: %s, %zu frames %dx%d (decoding excluded), single thread\n", path.c_str(), gray.size(), cam.width,
              cam.height);
  std::printf("per-frame minimum over %d passes (passes of the front-ends interleaved), then the median over frames\n",
              passes);
  double nf_fast = 0, nf_st = 0, nf_orb = 0;
  Passes pf, ps, po, pv;
  // The peer is the VINS-Mono front-end: Shi-Tomasi detection in every frame where a feature is
  // missing (detect_below_fraction 1). "FAST+KLT every frame" is the previous FAST front-end
  // (same, with a fixed FAST threshold), for reference.
  vio::FeatureTrackerOptions vins_options = tracker_options;
  vins_options.detect_below_fraction = 1.0;
  vio::FeatureTrackerOptions every_frame = vins_options;
  every_frame.fast_surplus_factor = 0;
  double nf_every = 0;
  // A warm-up so no side profits from a cold cache.
  FrontEndPass(tracker_options, vio::DetectorType::kFast, cam,
               {gray.begin(), gray.begin() + std::min<size_t>(10, gray.size())},
               {depth.begin(), depth.begin() + std::min<size_t>(10, depth.size())}, &nf_fast);
  for (int p = 0; p < passes; ++p) {
    pf.runs.push_back(FrontEndPass(tracker_options, vio::DetectorType::kFast, cam, gray, depth, &nf_fast));
    if (only_fast) continue;
    ps.runs.push_back(FrontEndPass(vins_options, vio::DetectorType::kShiTomasi, cam, gray, depth, &nf_st));
    pv.runs.push_back(FrontEndPass(every_frame, vio::DetectorType::kFast, cam, gray, depth, &nf_every));
    po.runs.push_back(FrontEndPass(tracker_options, vio::DetectorType::kOrb, cam, gray, depth, &nf_orb));
  }
  const Times tf = pf.Reduce(true), ts = ps.Reduce(true), to = po.Reduce(true);
  const Times tf_med = pf.Reduce(false), ts_med = ps.Reduce(false), to_med = po.Reduce(false);
  const Times tv = pv.Reduce(true), tv_med = pv.Reduce(false);
  PrintStages("FAST+KLT", tf);
  if (only_fast) {
    std::printf("FAST+KLT median ms/frame: wall %.3f, CPU %.3f (%.0f features); CPU mean %.3f; median over passes: CPU %.3f, mean %.3f\n",
                Median(tf.wall), Median(tf.cpu), nf_fast, Mean(tf.cpu), Median(tf_med.cpu), Mean(tf_med.cpu));
    return 0;
  }
  PrintStages("Shi-Tomasi+KLT (every frame)", ts);
  PrintStages("ORB+KLT", to);
  for (int k = 0; k < 2; ++k) {
    const char* what = k == 0 ? "wall" : "CPU";
    const double fast = Median(k == 0 ? tf.wall : tf.cpu), st = Median(k == 0 ? ts.wall : ts.cpu),
                 orb = Median(k == 0 ? to.wall : to.cpu);
    std::printf(
        "front-end median ms/frame (%s): FAST+KLT %.3f (%.0f features)   Shi-Tomasi+KLT %.3f (%.0f features)   "
        "ORB+KLT %.3f (%.0f features)\n",
        what, fast, nf_fast, st, nf_st, orb, nf_orb);
    std::printf("  ratio Shi-Tomasi / FAST: %.2fx   ORB / FAST: %.2fx\n", st / fast, orb / fast);
  }
  std::printf(
      "front-end CPU ms/frame, per-frame median over passes then median over frames: FAST+KLT %.3f   "
      "Shi-Tomasi+KLT %.3f   ORB+KLT %.3f   (ratio %.2fx)\n",
      Median(tf_med.cpu), Median(ts_med.cpu), Median(to_med.cpu), Median(ts_med.cpu) / Median(tf_med.cpu));
  std::printf(
      "front-end CPU ms/frame, mean over frames (min over passes / median over passes): FAST+KLT %.3f / %.3f   "
      "Shi-Tomasi+KLT %.3f / %.3f   ORB+KLT %.3f / %.3f\n",
      Mean(tf.cpu), Mean(tf_med.cpu), Mean(ts.cpu), Mean(ts_med.cpu), Mean(to.cpu), Mean(to_med.cpu));
  std::printf(
      "FAST+KLT with detection every frame and fixed threshold (previous front-end), CPU ms/frame: median %.3f / %.3f "
      "(min / median over passes), mean %.3f / %.3f, %.0f features, detect stage median %.3f\n",
      Median(tv.cpu), Median(tv_med.cpu), Mean(tv.cpu), Mean(tv_med.cpu), nf_every, Median(tv.detect));
  std::printf("  FAST+KLT KLT+check per feature: %.2f us (median stage %.3f ms / %.0f features)\n",
              1e3 * Median(tf.klt) / std::max(1.0, nf_fast), Median(tf.klt), nf_fast);

  // Whole odometry (FAST front-end + PnP + back-end), same per-frame minimum over passes (the
  // odometry is deterministic: RANSAC seeded, Ceres on one thread). Depth is fed as read (no
  // registration step for unregistered sensors, which vio_run adds).
  vio::OdometryOptions odometry_options;
  odometry_options.tracker = tracker_options;
  odometry_options.keyframe.min_parallax_interval_frames = kf_interval;
  std::vector<double> total, cpu, fe, tr, be;
  std::vector<std::vector<double>> cpu_runs(passes);
  size_t keyframes = 0;
  for (int p = 0; p < passes; ++p) {
    vio::RgbdOdometry odo(odometry_options, cam);
    for (size_t i = 0; i < gray.size(); ++i) {
      Stopwatch w;
      const double c0 = CpuMs();
      const auto r = odo.Process(i, static_cast<int64_t>(i) * 33333333, gray[i], depth[i]);
      const double c = CpuMs() - c0, t = w.ElapsedMs();
      cpu_runs[p].push_back(c);
      if (p == 0 && r.is_keyframe) ++keyframes;
      if (p == 0) {
        cpu.push_back(c);
        total.push_back(t);
        fe.push_back(r.frontend_ms);
        tr.push_back(r.tracking_ms);
        be.push_back(r.is_keyframe ? r.backend_ms : -1);
      } else {
        cpu[i] = std::min(cpu[i], c);
        total[i] = std::min(total[i], t);
        fe[i] = std::min(fe[i], r.frontend_ms);
        tr[i] = std::min(tr[i], r.tracking_ms);
        if (r.is_keyframe) be[i] = std::min(be[i], r.backend_ms);
      }
    }
  }
  be.erase(std::remove(be.begin(), be.end(), -1.0), be.end());
  double sum = 0, cpu_sum = 0;
  for (double t : total) sum += t;
  for (double t : cpu) cpu_sum += t;
  std::printf(
      "whole odometry (FAST): median %.2f ms/frame, mean %.2f ms/frame (front-end %.2f, PnP %.2f, back-end "
      "%.2f per keyframe on %zu keyframes) -> %.1f frames/s, real time at 30 Hz needs 33.3 ms\n",
      Median(total), sum / total.size(), Median(fe), Median(tr), Median(be), be.size(), 1000.0 * total.size() / sum);
  std::printf("whole odometry CPU (min over passes): median %.2f ms/frame, mean %.2f ms/frame -> %.1f frames/s of one core\n",
              Median(cpu), cpu_sum / cpu.size(), 1000.0 * cpu.size() / cpu_sum);
  std::vector<double> cpu_med(cpu.size());
  for (size_t i = 0; i < cpu.size(); ++i) {
    std::vector<double> v;
    for (const auto& r : cpu_runs) v.push_back(r[i]);
    cpu_med[i] = Median(v);
  }
  std::printf("whole odometry CPU (median over passes): median %.2f ms/frame, mean %.2f ms/frame; %zu keyframes of %zu frames\n",
              Median(cpu_med), Mean(cpu_med), keyframes, cpu.size());
  return 0;
}
