// bench_mvs --posed DATASET [--min_depth_m A --max_depth_m B] [--first_frame N --stride N --max_frames N]
//           [--min_baseline_ratio R --min_angle_deg D]   (mvs_depth's config keys views.min_baseline_ratio,
//           views.min_angle_deg: for a clip whose views are closer than the defaults allow) [--out DIR]
//   With --out DIR the outputs stay in DIR and include fused.ply (the fusion runs, as mvs_depth's
//   default); a dataset without depth (middlebury_mview, strecha) is then run without scores.
//   mvs::RunMvsDepth with its defaults (mvs_depth --dataset DATASET --no_fuse and the same range
//   and frame selection) into a scratch folder, then every keyframe's depth against the dataset's
//   depth of that frame: within 1 %, 5 %, 10 %, density, AbsRel, per keyframe and pooled, for the
//   written map (depth/<frame>.pfm: after the cost limit and the geometric-consistency filter) and
//   pooled for the cost-limited map before the filter (the COLMAP layout's .photometric.bin). A dataset whose
//   depth is not registered to colour (7-Scenes) is scored as is, pixel for pixel (stated in the
//   output). No peer runs here: a two-view rectified matcher does not apply to these posed views.
#include "bench_mvs_posed.h"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "semslam/core/timer.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/eval/depth_metrics.h"
#include "semslam/io/colmap_model.h"
#include "semslam/io/image_io.h"
#include "semslam/mvs/mvs_depth.h"

namespace semslam::bench {
namespace {

namespace fs = std::filesystem;

struct PosedScores {
  eval::DepthMetrics at1, at5, at10;
};

Expected<PosedScores> ScorePosedKeyframe(const Image<float>& est, const DepthImage& truth) {
  PosedScores s;
  eval::DepthMetricsOptions o;
  SEMSLAM_ASSIGN_OR_RETURN(s.at1, eval::ComputeDepthMetrics(est, truth, o));
  o.within_ratio = 0.05;
  SEMSLAM_ASSIGN_OR_RETURN(s.at5, eval::ComputeDepthMetrics(est, truth, o));
  o.within_ratio = 0.10;
  SEMSLAM_ASSIGN_OR_RETURN(s.at10, eval::ComputeDepthMetrics(est, truth, o));
  return s;
}

void PosedRow(const std::string& name, const PosedScores& s) {
  std::printf("| %-24s | %6.2f | %6.2f | %6.2f | %6.2f | %6.4f | %9zu |\n", name.c_str(), 100 * s.at1.within_fraction(),
              100 * s.at5.within_fraction(), 100 * s.at10.within_fraction(), 100 * s.at1.density(),
              s.at1.abs_rel(), s.at1.evaluated_pixels);
}

Status RunPosed(const PosedBenchArgs& a, const fs::path& out) {
  mvs::MvsDepthOptions o;
  o.dataset = a.dataset;
  o.out_dir = out;
  if (a.min_depth_m > 0) o.min_depth_m = a.min_depth_m;
  if (a.max_depth_m > 0) o.max_depth_m = a.max_depth_m;
  o.first_frame = a.first_frame;
  o.stride = a.stride;
  o.max_frames = a.max_frames;
  if (a.min_baseline_ratio > 0) o.views.min_baseline_ratio = a.min_baseline_ratio;
  if (a.min_angle_deg > 0) o.views.min_angle_deg = a.min_angle_deg;
  o.fuse = !a.out.empty();
  const double c0 = ProcessCpuSeconds();
  Stopwatch sw;
  SEMSLAM_ASSIGN_OR_RETURN(const mvs::MvsDepthSummary sum, mvs::RunMvsDepth(o));
  const double wall = sw.ElapsedSeconds(), cpu = ProcessCpuSeconds() - c0;
  SEMSLAM_ASSIGN_OR_RETURN(const auto src, datasets::OpenDataset(a.dataset));
  if (!src->has_depth()) {
    std::printf("## %s (layout %s, no depth): %zu posed frames, %zu keyframes, range %.2f-%.2f m, %zu fused points, "
                "%.1f s wall, %.1f s CPU; outputs in %s\n",
                a.dataset.c_str(), src->layout().c_str(), sum.frames_posed, sum.keyframes.size(), o.min_depth_m,
                o.max_depth_m, sum.fused_points, wall, cpu, out.string().c_str());
    for (const mvs::MvsKeyframeSummary& k : sum.keyframes)
      std::printf("  %s: %zu sources, %zu px after the cost limit, %zu consistent\n", k.frame.c_str(), k.sources.size(),
                  k.estimated_pixels, k.consistent_pixels);
    return Status::Ok();
  }
  std::printf("## %s (layout %s, %s): %zu posed frames, %zu keyframes, range %.2f-%.2f m, views.min_baseline_ratio "
              "%.3f, views.min_angle_deg %.2f, %.1f s wall, %.1f s CPU\n\n",
              a.dataset.c_str(), src->layout().c_str(),
              src->depth_registered_to_color() ? "depth registered to colour"
                                               : "depth NOT registered to colour: scored pixel for pixel as is",
              sum.frames_posed, sum.keyframes.size(), o.min_depth_m, o.max_depth_m, o.views.min_baseline_ratio,
              o.views.min_angle_deg, wall, cpu);
  for (const std::string& w : sum.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("| keyframe | within 1 %% | within 5 %% | within 10 %% | density %% | AbsRel | pixels |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  datasets::ReadOptions ro;
  ro.color = false;
  ro.imu = false;
  std::vector<eval::DepthMetrics> p1, p5, p10, c1, c5, c10;
  for (const mvs::MvsKeyframeSummary& k : sum.keyframes) {
    SEMSLAM_ASSIGN_OR_RETURN(const RgbdFrame f, src->Read(k.index, ro));
    SEMSLAM_ASSIGN_OR_RETURN(const Image<float> written, io::ReadFloatPfm(out / "depth" / (k.frame + ".pfm")));
    SEMSLAM_ASSIGN_OR_RETURN(const PosedScores s, ScorePosedKeyframe(written, f.depth));
    PosedRow(k.frame + " (" + std::to_string(k.sources.size()) + " src)", s);
    p1.push_back(s.at1), p5.push_back(s.at5), p10.push_back(s.at10);
    SEMSLAM_ASSIGN_OR_RETURN(
        const Image<float> photometric,
        io::ReadColmapDenseArray(out / "stereo" / "depth_maps" / (k.frame + ".png.photometric.bin")));
    SEMSLAM_ASSIGN_OR_RETURN(const PosedScores c, ScorePosedKeyframe(photometric, f.depth));
    c1.push_back(c.at1), c5.push_back(c.at5), c10.push_back(c.at10);
  }
  PosedRow("all", {eval::PoolDepthMetrics(p1), eval::PoolDepthMetrics(p5), eval::PoolDepthMetrics(p10)});
  PosedRow("all, cost limit only", {eval::PoolDepthMetrics(c1), eval::PoolDepthMetrics(c5), eval::PoolDepthMetrics(c10)});
  std::printf("\n");
  return Status::Ok();
}

}  // namespace

int RunPosedSection(const PosedBenchArgs& a) {
  const fs::path out =
      a.out.empty() ? fs::temp_directory_path() / ("bench_mvs_posed_" + std::to_string(::getpid())) : fs::path(a.out);
  const Status st = RunPosed(a, out);
  std::error_code ec;
  if (a.out.empty()) fs::remove_all(out, ec);
  if (!st.ok()) {
    std::fprintf(stderr, "bench_mvs: %s\n", st.message().c_str());
    return 2;
  }
  return 0;
}

}  // namespace semslam::bench
