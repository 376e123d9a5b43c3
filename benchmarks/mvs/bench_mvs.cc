// bench_mvs: CPU PatchMatch MVS (libs/mvs) on a synthetic terrain survey.
//   1. Seconds per keyframe at --width x --height (default 640x480) with the views the dynamic-
//      baseline selection picks (4-8), TBB over all cores and one thread, median of --reps runs,
//      beside OpenCV StereoSGBM (8-direction semi-global matching) on a rectified pair of the same
//      scene (same reference camera, the partner shifted along its x axis), timed in the same run.
//   2. With --pipeline: the keyframe pipeline of mvs_depth at --table_width (survey_nadir, 60 m over
//      18 m hills; every 2nd of 17 frames a keyframe, its views picked by the view selection, global
//      range): photometric PatchMatch, cost limit, then the consistency filter against 2 keyframes
//      either side, without and with the geometric-consistency pass (RunPatchMatchGeometric), pooled
//      depth metrics and CPU s per keyframe of each pass; and the ceiling: the truth pixels whose
//      point a neighbouring keyframe sees at all (the first / last keyframes' outer strips are not).
//   3. With --table: the accuracy of 004 Table 1's rows (error within 1 %, outliers > 10 %, RMSE,
//      mean error, density) over three flying heights and three relief levels scaled to the
//      generator (004: 800/1000/1200 m heights, 100/200/300 m relief), dynamic search domain and
//      global range side by side, printed beside 004's own numbers.
//   3. With --aloe DIR (instead of 1 and 2): two-view PatchMatch on the Middlebury Aloe pair against
//      StereoSGBM in the same run, bad-pixel rates against its disparity truth (bench_mvs_aloe.cc).
// Usage: bench_mvs [--width W] [--height H] [--reps N] [--iterations N] [--levels N] [--fine_iterations N]
//                  [--geom_iterations N] [--fine_near_only]
//                  [--no_single_thread] [--pipeline] [--table] [--table_width W]
//        bench_mvs --aloe ../shared/data/middlebury_aloe [--reps N]
//        bench_mvs --posed DATASET [--min_depth_m A] [--max_depth_m B] [--first_frame N] [--stride N]
//                  [--max_frames N] [--min_baseline_ratio R] [--min_angle_deg D] [--out DIR]
//                  (mvs_depth's defaults; depth within 1/5/10 %, bench_mvs_posed.cc)
// (--levels / --fine_iterations / --geom_iterations: PatchMatchOptions' members of those names, default theirs;
// --fine_near_only: fine_near_propagation_only.)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "bench_mvs_aloe.h"
#include "bench_mvs_posed.h"
#include "semslam/core/timer.h"
#include "semslam/eval/depth_metrics.h"
#include "semslam/mvs/consistency.h"
#include "semslam/mvs/patch_match.h"
#include "semslam/mvs/search_domain.h"
#include "semslam/mvs/view_selection.h"
#include "semslam/synth/renderer.h"
#include "semslam/synth/synth.h"

namespace {

using namespace semslam;  // benchmark main file, not a library

struct BenchArgs {
  int width = 640, height = 480, reps = 3, iterations = 4, table_width = 320;
  int levels = -1, fine_iterations = -1, geom_iterations = -1;  // -1: PatchMatchOptions' defaults
  bool table = false, single_thread = true, pipeline = false, fine_near_only = false;
  std::string aloe_dir;
  bench::PosedBenchArgs posed;
};

struct BenchScene {
  synth::SynthSetup setup;
  std::vector<mvs::MvsImage> images;
  std::vector<DepthImage> depth;
};

BenchScene MakeScene(int width, int height, double altitude, double hill, int frames) {
  synth::SynthOptions o;
  o.out_dir = "unused";
  o.scene = synth::SceneKind::kTerrain;
  o.trajectory = "survey_nadir";
  o.width = width;
  o.height = height;
  o.frames = frames;
  o.camera_rate_hz = 6.0 / (0.1 * altitude);  // frames 0.1 * altitude apart at 6 m/s
  o.altitude_m = altitude;
  o.terrain.size_m = 12.0 * altitude;
  o.terrain.hill_height_m = hill;
  o.terrain.buildings = 0;
  o.terrain.trees = 0;
  o.terrain.texture_scale_m = 0.5;
  auto setup = synth::PrepareSynth(o);
  if (!setup.ok()) {
    std::fprintf(stderr, "bench_mvs: %s\n", setup.status().ToString().c_str());
    std::exit(1);
  }
  BenchScene s{std::move(*setup), {}, {}};
  const synth::Renderer renderer(s.setup.scene);
  const synth::RenderCamera cam(s.setup.camera);
  for (const int64_t t : s.setup.frame_stamps_ns) {
    const Rigid3d pose = s.setup.WorldFromCam(t);
    synth::RenderedFrame f = renderer.Render(cam, pose);
    s.images.push_back({mvs::GrayFloat(f.color), s.setup.camera, pose});
    s.depth.push_back(std::move(f.depth));
  }
  return s;
}

std::vector<mvs::MvsImage> SelectSources(const BenchScene& s, size_t ref, double depth_guess) {
  std::vector<Rigid3d> poses;
  for (const auto& im : s.images) poses.push_back(im.world_from_cam);
  const auto scene = mvs::ReferenceScenePoints(s.setup.camera, poses[ref], {}, depth_guess);
  mvs::ViewSelectionOptions vo;
  vo.max_views = 6;
  std::vector<mvs::MvsImage> out;
  for (const auto& v : mvs::SelectSourceViews(ref, poses, s.setup.camera, scene, vo)) out.push_back(s.images[v.index]);
  return out;
}

// Process CPU seconds (all threads): the shared machine's load inflates wall time, not this.

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

eval::DepthMetrics Score(const DepthImage& est, const DepthImage& gt) {
  return eval::ComputeDepthMetrics(est, gt).value();
}

// StereoSGBM on a rectified pair: the reference camera and one shifted by `baseline` along its x axis.
void RunSgbm(const BenchScene& s, size_t ref, double baseline, int reps, double* seconds, double* cpu_seconds,
             eval::DepthMetrics* m) {
  const synth::Renderer renderer(s.setup.scene);
  const synth::RenderCamera cam(s.setup.camera);
  const Rigid3d left = s.images[ref].world_from_cam;
  Rigid3d right = left;
  right.translation += left.rotation * Eigen::Vector3d(baseline, 0, 0);
  const synth::RenderedFrame r = renderer.Render(cam, right);
  const mvs::MvsImage& l = s.images[ref];
  const int w = l.gray.width(), h = l.gray.height();
  cv::Mat lm(h, w, CV_8U), rm(h, w, CV_8U);
  const Image<float> rg = mvs::GrayFloat(r.color);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      lm.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(255 * l.gray.at(x, y)));
      rm.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(255 * rg.at(x, y)));
    }
  const double f = s.setup.camera.fx;
  const int max_disp = (static_cast<int>(std::ceil(f * baseline / 20.0 / 16.0)) + 1) * 16;  // down to 20 m
  auto sgbm = cv::StereoSGBM::create(0, max_disp, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 1, cv::StereoSGBM::MODE_HH4);
  cv::Mat disp;
  std::vector<double> times, cpu;
  for (int i = 0; i < reps; ++i) {
    const double c0 = ProcessCpuSeconds();
    Stopwatch sw;
    sgbm->compute(lm, rm, disp);
    times.push_back(sw.ElapsedSeconds());
    cpu.push_back(ProcessCpuSeconds() - c0);
  }
  *seconds = Median(times);
  *cpu_seconds = Median(cpu);
  DepthImage d(w, h, 1, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double dv = disp.at<int16_t>(y, x) / 16.0;
      if (dv > 0) d.at(x, y) = static_cast<float>(f * baseline / dv);
    }
  *m = Score(d, s.depth[ref]);
}

mvs::PatchMatchOptions PatchMatchOptionsFor(const BenchArgs& a) {
  mvs::PatchMatchOptions o;
  o.iterations = a.iterations;
  if (a.levels >= 1) o.pyramid_levels = a.levels;
  if (a.fine_iterations >= 0) o.fine_iterations = a.fine_iterations;
  if (a.geom_iterations >= 0) o.geom_iterations = a.geom_iterations;
  o.fine_near_propagation_only = a.fine_near_only;
  return o;
}

void PrintMetricsRow(const std::string& name, const eval::DepthMetrics& m) {
  std::printf("| %-34s | %7.2f | %6.2f | %7.3f | %7.3f | %6.2f |\n", name.c_str(), 100 * m.within_fraction(),
              100 * m.outlier_rate(), m.rmse_m(), m.mean_abs_m(), 100 * m.density());
}

void SpeedSection(const BenchArgs& a) {
  const BenchScene s = MakeScene(a.width, a.height, 60.0, 18.0, 13);
  const size_t ref = 6;
  const std::vector<mvs::MvsImage> src = SelectSources(s, ref, 60.0);
  mvs::PatchMatchOptions o = PatchMatchOptionsFor(a);
  const mvs::DepthDomain dom = mvs::GlobalDomain(a.width, a.height, 20.0, 200.0);
  std::vector<double> t_tbb, t_one, c_tbb, c_one;
  mvs::PatchMatchResult res;
  for (int i = 0; i < a.reps; ++i) {
    o.num_threads = 0;
    double c0 = ProcessCpuSeconds();
    Stopwatch sw;
    res = mvs::RunPatchMatch(s.images[ref], src, dom, o).value();
    t_tbb.push_back(sw.ElapsedSeconds());
    c_tbb.push_back(ProcessCpuSeconds() - c0);
    if (!a.single_thread) continue;
    o.num_threads = 1;
    c0 = ProcessCpuSeconds();
    sw.Restart();
    (void)mvs::RunPatchMatch(s.images[ref], src, dom, o).value();
    t_one.push_back(sw.ElapsedSeconds());
    c_one.push_back(ProcessCpuSeconds() - c0);
  }
  const eval::DepthMetrics pm = Score(mvs::ApplyCostLimit(res.depth, res.cost, 0.5), s.depth[ref]);
  double sgbm_s = 0, sgbm_cpu = 0;
  eval::DepthMetrics sg;
  RunSgbm(s, ref, 12.0, a.reps, &sgbm_s, &sgbm_cpu, &sg);
  std::printf("## Speed: %dx%d, %zu source views, %d iterations, median of %d runs (global range 20-200 m)\n\n",
              a.width, a.height, src.size(), a.iterations, a.reps);
  std::printf("| method | s per keyframe | vs StereoSGBM | CPU s | CPU vs StereoSGBM |\n|---|---|---|---|---|\n");
  std::printf("| mvs PatchMatch, TBB (all cores) | %.3f | %.2fx | %.3f | %.2fx |\n", Median(t_tbb),
              Median(t_tbb) / sgbm_s, Median(c_tbb), Median(c_tbb) / sgbm_cpu);
  if (a.single_thread)
    std::printf("| mvs PatchMatch, 1 thread | %.3f | %.2fx | %.3f | %.2fx |\n", Median(t_one),
                Median(t_one) / sgbm_s, Median(c_one), Median(c_one) / sgbm_cpu);
  std::printf("| OpenCV StereoSGBM (HH4, 1 rectified pair, 12 m) | %.3f | 1.00x | %.3f | 1.00x |\n", sgbm_s,
              sgbm_cpu);
  if (a.single_thread) std::printf("\nTBB speed-up over one thread: %.2fx\n", Median(t_one) / Median(t_tbb));
  std::printf("\n");
  std::printf("| depth of the same reference | within 1 %% | out %% | RMSE m | mean m | dens %% |\n");
  std::printf("|---|---|---|---|---|---|\n");
  PrintMetricsRow("mvs PatchMatch (cost <= 0.5)", pm);
  PrintMetricsRow("StereoSGBM", sg);
}

// Fraction of the truth pixels of keyframe k whose point lies inside a neighbouring keyframe's image.
double SeenByNeighbour(const BenchScene& s, const std::vector<size_t>& keys, size_t k, size_t* seen, size_t* total) {
  const Camera& cam = s.setup.camera;
  const DepthImage& gt = s.depth[keys[k]];
  for (int y = 0; y < gt.height(); ++y)
    for (int x = 0; x < gt.width(); ++x) {
      if (!(gt.at(x, y) > 0)) continue;
      ++*total;
      const Eigen::Vector3d pw =
          s.images[keys[k]].world_from_cam * *cam.Backproject(Eigen::Vector2d(x, y), gt.at(x, y));
      for (size_t j = k >= 2 ? k - 2 : 0; j < std::min(keys.size(), k + 3); ++j) {
        if (j == k) continue;
        const auto uv = cam.Project(s.images[keys[j]].world_from_cam.Inverse() * pw);
        if (uv && uv->x() >= 0 && uv->y() >= 0 && uv->x() <= cam.width - 1 && uv->y() <= cam.height - 1) {
          ++*seen;
          break;
        }
      }
    }
  return *total ? static_cast<double>(*seen) / static_cast<double>(*total) : 0.0;
}

// Pooled metrics of the maps after the consistency filter against 2 keyframes either side.
eval::DepthMetrics FilteredMetrics(const BenchScene& s, const std::vector<size_t>& keys,
                                   const std::vector<DepthImage>& maps) {
  std::vector<eval::DepthMetrics> per;
  for (size_t k = 0; k < keys.size(); ++k) {
    std::vector<mvs::PosedDepth> others;
    for (size_t j = k >= 2 ? k - 2 : 0; j < std::min(keys.size(), k + 3); ++j)
      if (j != k) others.push_back({maps[j], s.setup.camera, s.images[keys[j]].world_from_cam});
    const mvs::PosedDepth ref{maps[k], s.setup.camera, s.images[keys[k]].world_from_cam};
    per.push_back(Score(mvs::FilterGeometricConsistency(ref, others, mvs::ConsistencyOptions{}), s.depth[keys[k]]));
  }
  return eval::PoolDepthMetrics(per);
}

void PipelineSection(const BenchArgs& a) {
  const int w = a.table_width, h = a.table_width * 3 / 4;
  const BenchScene s = MakeScene(w, h, 60.0, 18.0, 17);
  std::vector<size_t> keys;
  for (size_t i = 0; i < s.images.size(); i += 2) keys.push_back(i);
  const mvs::PatchMatchOptions o = PatchMatchOptionsFor(a);
  const mvs::DepthDomain dom = mvs::GlobalDomain(w, h, 20.0, 200.0);
  std::vector<std::vector<mvs::MvsImage>> src;
  std::vector<mvs::PatchMatchResult> pm;
  std::vector<DepthImage> photo, geo;
  std::vector<eval::DepthMetrics> photo_only;
  double c0 = ProcessCpuSeconds();
  for (const size_t k : keys) {
    src.push_back(SelectSources(s, k, 60.0));
    pm.push_back(mvs::RunPatchMatch(s.images[k], src.back(), dom, o).value());
    photo.push_back(mvs::ApplyCostLimit(pm.back().depth, pm.back().cost, 0.5));
    photo_only.push_back(Score(photo.back(), s.depth[k]));
  }
  const double photo_cpu = (ProcessCpuSeconds() - c0) / static_cast<double>(keys.size());
  c0 = ProcessCpuSeconds();
  for (size_t k = 0; k < keys.size(); ++k) {
    std::vector<mvs::PosedDepth> nb;
    for (size_t j = k >= 2 ? k - 2 : 0; j < std::min(keys.size(), k + 3); ++j)
      if (j != k) nb.push_back({photo[j], s.setup.camera, s.images[keys[j]].world_from_cam});
    const auto g = mvs::RunPatchMatchGeometric(s.images[keys[k]], src[k], dom, o, pm[k], nb).value();
    geo.push_back(mvs::ApplyCostLimit(g.depth, g.cost, 0.5));
  }
  const double geo_cpu = (ProcessCpuSeconds() - c0) / static_cast<double>(keys.size());
  size_t seen = 0, total = 0;
  for (size_t k = 0; k < keys.size(); ++k) SeenByNeighbour(s, keys, k, &seen, &total);
  std::printf("\n## Keyframe pipeline (%dx%d, %zu keyframes 12 m apart, 60 m over 18 m hills, global range)\n\n",
              w, h, keys.size());
  std::printf("| depth maps | within 1 %% | out %% | RMSE m | mean m | dens %% |\n|---|---|---|---|---|---|\n");
  PrintMetricsRow("photometric, cost limit only", eval::PoolDepthMetrics(photo_only));
  PrintMetricsRow("photometric + consistency filter", FilteredMetrics(s, keys, photo));
  PrintMetricsRow("geometric pass + consistency filter", FilteredMetrics(s, keys, geo));
  std::printf("\nCeiling: %.2f %% of the truth pixels are seen by a neighbouring keyframe. CPU s per keyframe: "
              "photometric %.3f, geometric pass %.3f (geom_iterations %d).\n",
              100.0 * static_cast<double>(seen) / static_cast<double>(std::max<size_t>(1, total)), photo_cpu, geo_cpu,
              o.geom_iterations);
}

void TableSection(const BenchArgs& a) {
  // 004 Table 1 ("Ours"): within 1 % and outlier rate per flying height / relief.
  struct Case { const char* name; double altitude, hill, w004, o004; };
  const Case cases[] = {{"height 40 m (004: 800 m)", 40, 18, 83.741, 0.706},
                        {"height 60 m (004: 1000 m)", 60, 18, 81.542, 1.227},
                        {"height 80 m (004: 1200 m)", 80, 18, 85.974, 1.261},
                        {"relief 9 m (004: 100 m)", 60, 9, 77.273, 0.612},
                        {"relief 18 m (004: 200 m)", 60, 18, 83.791, 1.347},
                        {"relief 36 m (004: 300 m)", 60, 36, 78.389, 1.682}};
  const int w = a.table_width, h = a.table_width * 3 / 4;
  std::printf("\n## Accuracy (%dx%d, survey_nadir, one keyframe per case, cost <= 0.5, no consistency filter)\n\n",
              w, h);
  std::printf("| case | domain | within 1 %% | out %% | RMSE m | mean m | dens %% | 004 within 1 %% | 004 out %% |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    const BenchScene s = MakeScene(w, h, c.altitude, c.hill, 13);
    const size_t ref = 6;
    const auto src = SelectSources(s, ref, c.altitude);
    const mvs::PatchMatchOptions o = PatchMatchOptionsFor(a);
    const auto sparse = mvs::PointsFromDepth(s.depth[ref + 2], s.setup.camera, s.images[ref + 2].world_from_cam, 8);
    const auto plane = mvs::FitPlaneRansac(sparse, {}).value();
    const double dmin = 0.3 * c.altitude, dmax = 3.0 * c.altitude;
    const mvs::DepthDomain doms[2] = {
        mvs::DomainFromPlane(s.setup.camera, s.images[ref].world_from_cam, plane, dmin, dmax, {}),
        mvs::GlobalDomain(w, h, dmin, dmax)};
    for (int k = 0; k < 2; ++k) {
      const auto res = mvs::RunPatchMatch(s.images[ref], src, doms[k], o).value();
      const eval::DepthMetrics m = Score(mvs::ApplyCostLimit(res.depth, res.cost, 0.5), s.depth[ref]);
      std::printf("| %s | %s | %.2f | %.2f | %.3f | %.3f | %.2f | %.3f | %.3f |\n", c.name, k == 0 ? "dynamic" : "global",
                  100 * m.within_fraction(), 100 * m.outlier_rate(), m.rmse_m(), m.mean_abs_m(), 100 * m.density(),
                  c.w004, c.o004);
    }
  }
  std::printf("\n004 Table 2: 0.229 s per keyframe (TX2 GPU), density 93.391 %%.\n");
}

}  // namespace

int main(int argc, char** argv) {
  BenchArgs a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const auto next = [&]() { return i + 1 < argc ? std::atoi(argv[++i]) : 0; };
    if (k == "--width") a.width = next();
    else if (k == "--height") a.height = next();
    else if (k == "--reps") a.reps = std::max(1, next());
    else if (k == "--iterations") a.iterations = next();
    else if (k == "--table") a.table = true;
    else if (k == "--pipeline") a.pipeline = true;
    else if (k == "--fine_near_only") a.fine_near_only = true;
    else if (k == "--table_width") a.table_width = next();
    else if (k == "--levels") a.levels = next();
    else if (k == "--fine_iterations") a.fine_iterations = next();
    else if (k == "--geom_iterations") a.geom_iterations = next();
    else if (k == "--no_single_thread") a.single_thread = false;
    else if (k == "--aloe" && i + 1 < argc) a.aloe_dir = argv[++i];
    else if (k == "--posed" && i + 1 < argc) a.posed.dataset = argv[++i];
    else if (k == "--min_depth_m" && i + 1 < argc) a.posed.min_depth_m = std::atof(argv[++i]);
    else if (k == "--max_depth_m" && i + 1 < argc) a.posed.max_depth_m = std::atof(argv[++i]);
    else if (k == "--first_frame") a.posed.first_frame = static_cast<size_t>(std::max(0, next()));
    else if (k == "--stride") a.posed.stride = static_cast<size_t>(std::max(1, next()));
    else if (k == "--max_frames") a.posed.max_frames = static_cast<size_t>(std::max(0, next()));
    else if (k == "--min_baseline_ratio" && i + 1 < argc) a.posed.min_baseline_ratio = std::atof(argv[++i]);
    else if (k == "--min_angle_deg" && i + 1 < argc) a.posed.min_angle_deg = std::atof(argv[++i]);
    else if (k == "--out" && i + 1 < argc) a.posed.out = argv[++i];
    else {
      std::fprintf(stderr, "bench_mvs: unknown argument %s\n", k.c_str());
      return 2;
    }
  }
  if (!a.aloe_dir.empty()) return bench::RunAloeSection(a.aloe_dir, a.reps);
#ifdef BENCH_MVS_HAS_POSED
  if (!a.posed.dataset.empty()) return bench::RunPosedSection(a.posed);
#else
  if (!a.posed.dataset.empty()) {
    std::fprintf(stderr, "bench_mvs: --posed needs semslam::mvs_pipeline (datasets + io), not built here\n");
    return 2;
  }
#endif
  SpeedSection(a);
  if (a.pipeline) PipelineSection(a);
  if (a.table) TableSection(a);
  return 0;
}
