// eval_ate's plots (plots/*.svg): which series each chart shows. The SVG writer is
// trajectory_report_svg.cc.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "semslam/eval/trajectory_report.h"
#include "number_text.h"

namespace semslam::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kAxisNames[] = {"x", "y", "z"};

double Seconds(int64_t t_ns, int64_t t0_ns) { return NsToSeconds(t_ns - t0_ns); }

// Roll, pitch, yaw in degrees (R = Rz(yaw) Ry(pitch) Rx(roll), evo's "sxyz").
Eigen::Vector3d Rpy(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return Eigen::Vector3d(roll, pitch, yaw) * 180.0 / M_PI;
}

// A value over the paired stamps, with a NaN point (a break in the line) wherever consecutive
// pairs are further apart than the completion gap.
SvgSeries OverTime(const std::string& label, const std::string& color, const TrajectoryEvaluation& e,
                   const std::vector<double>& values, int64_t t0_ns) {
  SvgSeries s{label, {}, color, false};
  const auto& t = e.matches.gt_t_ns;
  const double gap = e.completion.max_gap_s;
  for (size_t i = 0; i < values.size() && i < t.size(); ++i) {
    if (i > 0 && gap > 0 && Seconds(t[i], t[i - 1]) > gap) s.points.emplace_back(kNaN, kNaN);
    s.points.emplace_back(Seconds(t[i], t0_ns), values[i]);
  }
  return s;
}

// Horizontal line at v across the series' time range.
SvgSeries Level(const std::string& label, const std::string& color, const SvgSeries& over, double v, bool dotted) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : over.points)
    if (p.allFinite()) lo = std::min(lo, p.x()), hi = std::max(hi, p.x());
  SvgSeries s{label, {}, color, !dotted};
  s.dotted = dotted;
  if (lo <= hi) s.points = {Eigen::Vector2d(lo, v), Eigen::Vector2d(hi, v)};
  return s;
}

// An error over time per estimate, with its mean (dashed) and median (dotted) lines.
std::string ErrorOverTime(const std::string& title, const std::string& y_label, const std::string& unit,
                          const std::vector<TrajectoryEvaluation>& estimates,
                          const std::vector<std::vector<double>>& values, const std::vector<ErrorStats>& stats,
                          int64_t t0_ns, int decimals) {
  std::vector<SvgSeries> series, levels;
  for (size_t k = 0; k < estimates.size(); ++k) {
    const std::string color = SvgPaletteColor(k);
    series.push_back(OverTime(estimates[k].name, color, estimates[k], values[k], t0_ns));
    if (stats[k].count == 0) continue;
    levels.push_back(Level(estimates[k].name + " mean " + internal::FixedText(stats[k].mean, decimals) + " " + unit, color,
                           series.back(), stats[k].mean, false));
    levels.push_back(Level(estimates[k].name + " median " + internal::FixedText(stats[k].median, decimals) + " " + unit, color,
                           series.back(), stats[k].median, true));
  }
  series.insert(series.end(), levels.begin(), levels.end());
  return SvgLineChart(title, "t - t0 [s]", y_label, series, false);
}

// The RPE error per pair, at the stamp of the pair's first pose (NaN-free: a pair spans a gap).
std::string RpeOverTime(const EvalAteOptions& options, const std::vector<TrajectoryEvaluation>& estimates,
                        int64_t t0_ns) {
  std::vector<SvgSeries> series;
  for (size_t k = 0; k < estimates.size(); ++k) {
    const auto& e = estimates[k];
    SvgSeries s{e.name, {}, SvgPaletteColor(k), false};
    if (e.rpe)
      for (size_t i = 0; i < e.rpe->pairs.size(); ++i)
        s.points.emplace_back(Seconds(e.matches.gt_t_ns[e.rpe->pairs[i].first], t0_ns), e.rpe->translation_errors_m[i]);
    series.push_back(std::move(s));
  }
  std::ostringstream delta;
  delta << options.evaluation.rpe.delta << " " << DeltaUnitName(options.evaluation.rpe.unit);
  return SvgLineChart("RPE translation error over time (delta " + delta.str() + ")", "t - t0 [s]",
                      "error [m / " + delta.str() + "]", series, false);
}

// One trajectory's line in the over-time charts: its stamps, poses and style; a point further
// than gap_s from the previous one starts a new piece (gap_s 0: never).
struct PlotPoseLine {
  SvgSeries style;
  const std::vector<int64_t>* t_ns = nullptr;
  std::vector<Rigid3d> poses;
  double gap_s = 0;
};

SvgSeries PlotPoseLineSeries(const PlotPoseLine& line, const std::vector<double>& values, int64_t t0_ns) {
  SvgSeries s = line.style;
  const auto& t = *line.t_ns;
  for (size_t i = 0; i < values.size() && i < t.size(); ++i) {
    if (i > 0 && line.gap_s > 0 && Seconds(t[i], t[i - 1]) > line.gap_s) s.points.emplace_back(kNaN, kNaN);
    s.points.emplace_back(Seconds(t[i], t0_ns), values[i]);
  }
  return s;
}

// x, y, z (or roll, pitch, yaw) over time: one stacked chart per component, one series per line.
std::string ComponentsOverTime(const std::vector<PlotPoseLine>& lines, int64_t t0, bool rpy,
                               const std::string& title_suffix) {
  const std::array<const char*, 3> names = rpy ? std::array<const char*, 3>{"roll", "pitch", "yaw"}
                                               : std::array<const char*, 3>{"x", "y", "z"};
  auto component = [&](const Rigid3d& p, int c) { return rpy ? Rpy(p.rotation)(c) : p.translation(c); };
  std::vector<std::string> charts;
  for (int c = 0; c < 3; ++c) {
    std::vector<SvgSeries> series;
    for (const PlotPoseLine& line : lines) {
      std::vector<double> v;
      v.reserve(line.poses.size());
      for (const auto& p : line.poses) v.push_back(component(p, c));
      series.push_back(PlotPoseLineSeries(line, v, t0));
    }
    const std::string unit = rpy ? " [deg]" : " [m]";
    charts.push_back(SvgLineChart(std::string(names[c]) + " over time" + title_suffix, "t - t0 [s]",
                                  std::string(names[c]) + unit, series, false));
  }
  return SvgStack(charts);
}

// The GT (black, dashed, every pose) and the aligned estimates at their paired GT stamps.
std::vector<PlotPoseLine> EvaluationPoseLines(const Trajectory& gt, const std::vector<TrajectoryEvaluation>& estimates) {
  std::vector<PlotPoseLine> lines;
  lines.push_back({SvgSeries{"ground truth", {}, "#000000", true}, &gt.stamps(), gt.poses(), 0});
  for (size_t k = 0; k < estimates.size(); ++k)
    lines.push_back({SvgSeries{estimates[k].name, {}, SvgPaletteColor(k), false}, &estimates[k].matches.gt_t_ns,
                     estimates[k].est_aligned, estimates[k].completion.max_gap_s});
  return lines;
}

}  // namespace

std::pair<int, int> TopViewAxes(const std::string& plot_plane, const Trajectory& gt) {
  if (plot_plane == "xz") return {0, 2};
  if (plot_plane == "yz") return {1, 2};
  if (plot_plane != "auto" || gt.empty()) return {0, 1};
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& p : gt.poses()) {
    lo = lo.cwiseMin(p.translation);
    hi = hi.cwiseMax(p.translation);
  }
  const Eigen::Vector3d extent = hi - lo;
  // Drop the axis of smallest extent (ties keep x-y).
  int smallest = 2;
  for (int a = 1; a >= 0; --a)
    if (extent(a) < extent(smallest)) smallest = a;
  if (smallest == 0) return {1, 2};
  if (smallest == 1) return {0, 2};
  return {0, 1};
}

std::map<std::string, std::string> MakeTrajectoryPlots(const EvalAteOptions& options, const Trajectory& gt,
                                                       const std::vector<TrajectoryEvaluation>& estimates) {
  std::map<std::string, std::string> plots;
  if (estimates.empty()) return plots;
  const auto [a, b] = TopViewAxes(options.plot_plane, gt);
  std::vector<SvgSeries> top;
  SvgSeries gt_series{"ground truth", {}, "#000000", true};
  gt_series.points.reserve(gt.size());
  for (const auto& p : gt.poses()) gt_series.points.emplace_back(p.translation(a), p.translation(b));
  top.push_back(std::move(gt_series));
  std::vector<SvgBox> boxes;
  std::vector<std::vector<double>> ate, rot;
  std::vector<ErrorStats> ate_stats, rot_stats;
  const int64_t t0 = gt.empty() ? 0 : gt.start_ns();
  for (size_t k = 0; k < estimates.size(); ++k) {
    const auto& e = estimates[k];
    SvgSeries s{e.name, {}, SvgPaletteColor(k), false};
    for (const auto& p : e.est_aligned) s.points.emplace_back(p.translation(a), p.translation(b));
    top.push_back(std::move(s));
    ate.push_back(e.ate.translation_errors_m);
    rot.push_back(e.ate.rotation_errors_deg);
    ate_stats.push_back(e.ate.translation_m);
    rot_stats.push_back(e.ate.rotation_deg);
    for (const auto& r : e.relative)
      boxes.push_back({internal::FixedText(r.percentage, 0) + "% (" + internal::FixedText(r.length_m, 1) + " m)", e.name, r.translation_m,
                       SvgPaletteColor(k)});
  }
  const std::string plane = std::string(kAxisNames[a]) + "-" + kAxisNames[b];
  plots["top_view.svg"] = SvgLineChart(
      "Top view (" + plane + "), aligned (" + std::string(AlignmentMethodName(options.evaluation.alignment.method)) + ")",
      std::string(kAxisNames[a]) + " [m]", std::string(kAxisNames[b]) + " [m]", top, true);
  // The first estimate's path coloured by its ATE (a gap breaks it: no segment spans two pairs
  // further apart than the completion gap).
  {
    const auto& e = estimates.front();
    SvgSeries path{e.name, {}, SvgPaletteColor(0), false};
    std::vector<double> values;
    const double gap = e.completion.max_gap_s;
    for (size_t i = 0; i < e.est_aligned.size(); ++i) {
      if (i > 0 && gap > 0 && Seconds(e.matches.gt_t_ns[i], e.matches.gt_t_ns[i - 1]) > gap) {
        path.points.emplace_back(kNaN, kNaN);
        values.push_back(kNaN);
      }
      path.points.emplace_back(e.est_aligned[i].translation(a), e.est_aligned[i].translation(b));
      values.push_back(e.ate.translation_errors_m[i]);
    }
    plots["top_view_ate.svg"] = SvgErrorColoredPath("Top view (" + plane + "), " + e.name + " coloured by ATE",
                                                    std::string(kAxisNames[a]) + " [m]",
                                                    std::string(kAxisNames[b]) + " [m]", top.front(), path, values,
                                                    "ATE [m]");
  }
  plots["ate_over_time.svg"] =
      ErrorOverTime("ATE translation error over time", "error [m]", "m", estimates, ate, ate_stats, t0, 4);
  plots["rotation_error_over_time.svg"] =
      ErrorOverTime("ATE rotation error over time", "error [deg]", "deg", estimates, rot, rot_stats, t0, 3);
  if (options.evaluation.compute_rpe) plots["rpe_over_time.svg"] = RpeOverTime(options, estimates, t0);
  const std::vector<PlotPoseLine> lines = EvaluationPoseLines(gt, estimates);
  plots["xyz_over_time.svg"] = ComponentsOverTime(lines, t0, false, " (aligned)");
  plots["rpy_over_time.svg"] = ComponentsOverTime(lines, t0, true, " (aligned)");
  plots["relative_error_boxplot.svg"] =
      SvgBoxplotChart("Relative translation error per sub-trajectory length", "error [m]", boxes);
  return plots;
}

namespace {

// A trajectory's own gap: max(0.5 s, 10 x its median stamp step), the completion's automatic rule.
double TrajectoryPlotGapS(const Trajectory& t) {
  std::vector<double> steps;
  for (size_t i = 1; i < t.size(); ++i) steps.push_back(Seconds(t.stamp(i), t.stamp(i - 1)));
  if (steps.empty()) return 0;
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  return std::max(0.5, 10.0 * steps[steps.size() / 2]);
}

}  // namespace

std::map<std::string, std::string> MakeTrajectoryOnlyPlots(const std::string& plot_plane,
                                                           const std::vector<std::string>& names,
                                                           const std::vector<Trajectory>& trajectories) {
  std::map<std::string, std::string> plots;
  if (trajectories.empty()) return plots;
  const auto [a, b] = TopViewAxes(plot_plane, trajectories.front());
  std::vector<SvgSeries> top;
  std::vector<PlotPoseLine> lines;
  int64_t t0 = std::numeric_limits<int64_t>::max();
  for (size_t k = 0; k < trajectories.size(); ++k) {
    const Trajectory& t = trajectories[k];
    const double gap = TrajectoryPlotGapS(t);
    SvgSeries s{names[k], {}, SvgPaletteColor(k), false};
    for (size_t i = 0; i < t.size(); ++i) {
      if (i > 0 && gap > 0 && Seconds(t.stamp(i), t.stamp(i - 1)) > gap) s.points.emplace_back(kNaN, kNaN);
      s.points.emplace_back(t.pose(i).translation(a), t.pose(i).translation(b));
    }
    top.push_back(std::move(s));
    lines.push_back({SvgSeries{names[k], {}, SvgPaletteColor(k), false}, &t.stamps(), t.poses(), gap});
    if (!t.empty()) t0 = std::min(t0, t.start_ns());
  }
  if (t0 == std::numeric_limits<int64_t>::max()) t0 = 0;
  const std::string plane = std::string(kAxisNames[a]) + "-" + kAxisNames[b];
  plots["top_view.svg"] = SvgLineChart("Top view (" + plane + ")", std::string(kAxisNames[a]) + " [m]",
                                       std::string(kAxisNames[b]) + " [m]", top, true);
  plots["xyz_over_time.svg"] = ComponentsOverTime(lines, t0, false, "");
  plots["rpy_over_time.svg"] = ComponentsOverTime(lines, t0, true, "");
  return plots;
}

}  // namespace semslam::eval
