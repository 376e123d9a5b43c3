#include "semslam/eval/trajectory_report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "json_finite.h"
#include "semslam/core/file_util.h"
#include "semslam/core/logging.h"
#include "semslam/io/table.h"
#include "semslam/io/trajectory_io.h"

namespace semslam::eval {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json StatsJson(const ErrorStats& s) {
  return json{{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
              {"min", s.min},   {"max", s.max},   {"count", s.count}};
}

json BoxJson(const BoxplotStats& b) {
  return json{{"count", b.count},
              {"min", b.min},
              {"q1", b.q1},
              {"median", b.median},
              {"q3", b.q3},
              {"max", b.max},
              {"whisker_low", b.whisker_low},
              {"whisker_high", b.whisker_high},
              {"mean", b.mean}};
}

std::string Fixed(double v, int p) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(p);
  s << v;
  return s.str();
}

Expected<Trajectory> LoadTrajectory(const fs::path& path, const std::string& format, const fs::path& times,
                                    const std::string& duplicates) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFound(path.string() + ": trajectory file does not exist");
  io::TrajectoryReadOptions o;
  SEMSLAM_ASSIGN_OR_RETURN(o.format, io::ParseTrajectoryFormat(format));
  o.kitti_times = times;
  if (duplicates == "first") o.duplicate_stamps = io::DuplicateStamps::kKeepFirst;
  if (duplicates == "last") o.duplicate_stamps = io::DuplicateStamps::kKeepLast;
  auto traj = io::ReadTrajectory(path, o);
  if (!traj.ok() && traj.status().message().find("timestamp") != std::string::npos) {
    // A stamp too large for seconds (int64 ns overflow): most likely nanoseconds in a TUM file.
    const std::string& m = traj.status().message();
    const size_t a = m.find('\''), b = a == std::string::npos ? a : m.find('\'', a + 1);
    double v = 0;
    if (b != std::string::npos && ParseDouble(m.substr(a + 1, b - a - 1), &v) && std::abs(v) > 1e11)
      return Status(traj.status().code(), m + " (a stamp of " + m.substr(a + 1, b - a - 1) +
                                              " s looks like nanoseconds: TUM files hold seconds; EuRoC CSV "
                                              "files hold ns, read them with --gt_format/--est_format euroc)");
  }
  if (!traj.ok() && duplicates == "error" && traj.status().message().find("duplicated stamp") != std::string::npos) {
    return Status(traj.status().code(),
                  traj.status().message() +
                      " (TUM's evaluate_ate.py silently keeps the last of equal stamps: --duplicate_stamps last does "
                      "the same, --duplicate_stamps first keeps the first)");
  }
  return traj;
}

json EvaluationJson(const TrajectoryEvaluation& e, const std::string& path) {
  json j;
  j["name"] = e.name;
  if (!path.empty()) j["path"] = path;
  json ate = StatsJson(e.ate.translation_m);
  ate["pairs"] = e.matches.size();
  j["ate"] = ate;
  j["ate_rotation_deg"] = StatsJson(e.ate.rotation_deg);
  const auto& a = e.alignment;
  const Eigen::Quaterniond q = a.gt_from_est.rotation;
  j["scale"] = a.scale();
  j["alignment"] = json{
      {"method", AlignmentMethodName(a.method)},
      {"scale", a.scale()},
      {"pairs_used", a.pairs_used},
      {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}},
      {"translation", {a.gt_from_est.translation.x(), a.gt_from_est.translation.y(), a.gt_from_est.translation.z()}}};
  if (e.rpe) {
    j["rpe"] = json{{"translation_m", StatsJson(e.rpe->translation_m)},
                    {"rotation_deg", StatsJson(e.rpe->rotation_deg)},
                    {"pairs", e.rpe->pairs.size()}};
  } else {
    j["rpe"] = json{{"note", e.rpe_note}};
  }
  json kitti{{"segments", e.kitti.segments},
             {"t_err_percent", e.kitti.t_err_percent},
             {"r_err_deg_per_m", e.kitti.r_err_deg_per_m},
             {"r_err_deg_per_100m", 100.0 * e.kitti.r_err_deg_per_m}};
  json per = json::array();
  for (const auto& pl : e.kitti.per_length)
    per.push_back({{"length_m", pl.length_m},
                   {"segments", pl.segments},
                   {"t_err_percent", pl.t_err_percent},
                   {"r_err_deg_per_m", pl.r_err_deg_per_m}});
  kitti["per_length"] = per;
  j["kitti"] = kitti;
  json rel = json::array();
  for (const auto& r : e.relative)
    rel.push_back({{"percentage", r.percentage},
                   {"length_m", r.length_m},
                   {"samples", r.samples},
                   {"translation_m", BoxJson(r.translation_m)},
                   {"translation_percent", BoxJson(r.translation_percent)},
                   {"rotation_deg", BoxJson(r.rotation_deg)},
                   {"yaw_deg", BoxJson(r.yaw_deg)},
                   {"translation_stats_m", StatsJson(r.translation_stats_m)}});
  j["relative_error"] = rel;
  const auto& c = e.completion;
  j["completion"] = json{{"time_fraction", c.time_fraction},
                         {"pose_fraction", c.pose_fraction},
                         {"covered_s", c.covered_s},
                         {"gt_span_s", c.gt_span_s},
                         {"gt_poses_covered", c.gt_poses_covered},
                         {"gt_poses", c.gt_poses},
                         {"max_gap_s", c.max_gap_s},
                         {"gaps", c.gaps}};
  return j;
}

const std::vector<std::string>& TableColumns() {
  static const std::vector<std::string> kColumns = {"method",
                                                    "sequence",
                                                    "align",
                                                    "pairs",
                                                    "ate_rmse_m",
                                                    "ate_mean_m",
                                                    "ate_median_m",
                                                    "ate_std_m",
                                                    "ate_max_m",
                                                    "ate_rot_rmse_deg",
                                                    "scale",
                                                    "rpe_trans_rmse_m",
                                                    "rpe_rot_rmse_deg",
                                                    "kitti_t_err_pct",
                                                    "kitti_r_err_deg_per_m",
                                                    "completion_time",
                                                    "completion_poses"};
  return kColumns;
}

double Get(const json& j, const std::vector<std::string>& keys, bool* found) {
  const json* p = &j;
  for (const auto& k : keys) {
    if (!p->is_object() || !p->contains(k)) {
      *found = false;
      return 0;
    }
    p = &(*p)[k];
  }
  if (!p->is_number()) {
    *found = false;
    return 0;
  }
  *found = true;
  return p->get<double>();
}

std::vector<io::TableCell> RowFromJson(const json& e, const std::string& sequence) {
  std::vector<io::TableCell> row;
  row.emplace_back(e.value("name", std::string("?")));
  row.emplace_back(sequence);
  row.emplace_back(e.contains("alignment") ? e["alignment"].value("method", std::string("")) : std::string(""));
  auto num = [&](const std::vector<std::string>& keys) -> io::TableCell {
    bool found = false;
    const double v = Get(e, keys, &found);
    return found ? io::TableCell(v) : io::TableCell(std::monostate{});
  };
  bool found = false;
  const double pairs = Get(e, {"ate", "pairs"}, &found);
  row.push_back(found ? io::TableCell(static_cast<int64_t>(pairs)) : io::TableCell(std::monostate{}));
  row.push_back(num({"ate", "rmse"}));
  row.push_back(num({"ate", "mean"}));
  row.push_back(num({"ate", "median"}));
  row.push_back(num({"ate", "std"}));
  row.push_back(num({"ate", "max"}));
  row.push_back(num({"ate_rotation_deg", "rmse"}));
  row.push_back(num({"scale"}));
  row.push_back(num({"rpe", "translation_m", "rmse"}));
  row.push_back(num({"rpe", "rotation_deg", "rmse"}));
  const double segs = Get(e, {"kitti", "segments"}, &found);
  if (found && segs > 0) {
    row.push_back(num({"kitti", "t_err_percent"}));
    row.push_back(num({"kitti", "r_err_deg_per_m"}));
  } else {
    row.emplace_back(std::monostate{});
    row.emplace_back(std::monostate{});
  }
  row.push_back(num({"completion", "time_fraction"}));
  row.push_back(num({"completion", "pose_fraction"}));
  return row;
}

Status CheckFormats(const std::vector<std::string>& formats) {
  for (const auto& f : formats)
    if (f != "md" && f != "csv" && f != "json" && f != "tex")
      return InvalidArgument("unknown table format '" + f + "' (expected md, csv, json, tex)");
  return Status::Ok();
}

// Table files: <stem>.md/.csv/.tex and <stem>_table.json (so results.json stays the report).
Status WriteTables(const io::ResultTable& table, const fs::path& dir, const std::string& stem,
                   const std::vector<std::string>& formats, std::vector<fs::path>* written) {
  for (const auto& f : formats) {
    const fs::path p = dir / (f == "json" ? stem + "_table.json" : stem + "." + f);
    SEMSLAM_RETURN_IF_ERROR(table.Write(p));
    written->push_back(p);
  }
  return Status::Ok();
}

std::string SafeName(const std::string& name) {
  std::string o;
  for (char c : name) o += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return o.empty() ? "estimate" : o;
}

bool IsFinitePose(const Rigid3d& p) { return p.translation.allFinite() && p.rotation.coeffs().allFinite(); }

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

// "pose pair 3 (estimate pose 7 at t = 1.5 s, GT t = 1.5 s)".
std::string PairName(const PoseMatches& m, size_t k) {
  return "pose pair " + std::to_string(k) + " (estimate pose " + std::to_string(m.est_index[k]) + " at t = " +
         FormatNsAsSeconds(m.est_t_ns[k], 6) + " s, GT t = " + FormatNsAsSeconds(m.gt_t_ns[k], 6) + " s)";
}

// Every paired pose finite (the readers reject NaN, but a caller's Trajectory may hold one).
Status CheckPairedPosesFinite(const PoseMatches& m, const std::string& gt_name, const std::string& est_name) {
  for (size_t k = 0; k < m.size(); ++k) {
    if (!IsFinitePose(m.est[k]))
      return InvalidArgument(est_name + ": " + PairName(m, k) + ": the estimate pose is not finite (position " +
                             Vec(m.est[k].translation) + ")");
    if (!IsFinitePose(m.gt[k]))
      return InvalidArgument(gt_name + ": " + PairName(m, k) + ": the GT pose is not finite (position " +
                             Vec(m.gt[k].translation) + ")");
  }
  return Status::Ok();
}

// The first pair whose ATE or RPE is not finite (positions so large that differences or squares
// overflow double), then any other non-finite value of the evaluation's report.
Status CheckMetricsFinite(const TrajectoryEvaluation& e, const std::string& est_name) {
  const std::string hint = ": positions this large cannot be evaluated in double precision";
  for (size_t k = 0; k < e.ate.translation_errors_m.size(); ++k) {
    const double t = e.ate.translation_errors_m[k], r = e.ate.rotation_errors_deg[k];
    if (!std::isfinite(t) || !std::isfinite(r))
      return InvalidArgument(est_name + ": the ATE of " + PairName(e.matches, k) + " is not finite (" +
                             internal::NonFiniteName(std::isfinite(t) ? r : t) + "; aligned estimate at " +
                             Vec(e.est_aligned[k].translation) + " m, GT at " + Vec(e.matches.gt[k].translation) +
                             " m)" + hint);
  }
  if (e.rpe) {
    for (size_t k = 0; k < e.rpe->pairs.size(); ++k) {
      if (std::isfinite(e.rpe->translation_errors_m[k]) && std::isfinite(e.rpe->rotation_errors_deg[k])) continue;
      const auto [i, j] = e.rpe->pairs[k];
      return InvalidArgument(est_name + ": the RPE between " + PairName(e.matches, i) + " and pose pair " +
                             std::to_string(j) + " is not finite" + hint);
    }
  }
  const auto bad = internal::FirstNonFinite(EvaluationJson(e, ""));
  if (bad)
    return InvalidArgument(est_name + ": metric " + bad->key + " is " + internal::NonFiniteName(bad->value) +
                           " (errors too large to summarize in double precision); no report is written");
  return Status::Ok();
}

}  // namespace

Status TrajectoryEvaluationOptions::Check() const {
  SEMSLAM_RETURN_IF_ERROR(association.Check());
  SEMSLAM_RETURN_IF_ERROR(alignment.Check());
  if (compute_rpe) SEMSLAM_RETURN_IF_ERROR(rpe.Check());
  if (compute_kitti) SEMSLAM_RETURN_IF_ERROR(kitti.Check());
  if (compute_relative) SEMSLAM_RETURN_IF_ERROR(relative.Check());
  if (!std::isfinite(completion_max_gap_s) || completion_max_gap_s < 0)
    return InvalidArgument("completion_max_gap must be >= 0 seconds (0 = automatic)");
  return Status::Ok();
}

Expected<TrajectoryEvaluation> EvaluateTrajectory(const Trajectory& gt, const Trajectory& est,
                                                  const TrajectoryEvaluationOptions& options,
                                                  const std::string& gt_name, const std::string& est_name) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  TrajectoryEvaluation e;
  e.name = est_name;
  SEMSLAM_ASSIGN_OR_RETURN(e.matches, MatchTrajectories(gt, est, options.association, gt_name, est_name));
  SEMSLAM_RETURN_IF_ERROR(CheckPairedPosesFinite(e.matches, gt_name, est_name));
  auto aligned = AlignTrajectories(e.matches.gt, e.matches.est, e.matches.gt_t_ns, options.alignment);
  if (!aligned.ok()) return aligned.status().WithContext(est_name + " vs " + gt_name);
  e.alignment = *aligned;
  e.est_aligned = ApplyAlignment(e.alignment.gt_from_est, e.matches.est);
  e.ate = ComputeAte(e.matches.gt, e.est_aligned);
  if (options.compute_rpe) {
    auto rpe = ComputeRpe(e.matches.gt, e.est_aligned, e.matches.gt_t_ns, options.rpe);
    if (rpe.ok())
      e.rpe = std::move(rpe).value();
    else
      e.rpe_note = rpe.status().message();
  }
  if (options.compute_kitti) e.kitti = ComputeKittiError(e.matches.gt, e.est_aligned, options.kitti);
  if (options.compute_relative) {
    // rpg: relative errors on the unaligned estimate with the alignment's scale.
    e.relative = ComputeRelativeError(e.matches.gt, e.matches.est, e.alignment.scale(), options.relative);
  }
  // Completion against the GT inside the evaluated time window.
  std::vector<int64_t> gt_stamps;
  const int64_t lo = options.association.t_start_s
                         ? gt.start_ns() + static_cast<int64_t>(std::llround(*options.association.t_start_s * 1e9))
                         : std::numeric_limits<int64_t>::min();
  const int64_t hi = options.association.t_end_s
                         ? gt.start_ns() + static_cast<int64_t>(std::llround(*options.association.t_end_s * 1e9))
                         : std::numeric_limits<int64_t>::max();
  for (int64_t t : gt.stamps())
    if (t >= lo && t <= hi) gt_stamps.push_back(t);
  e.completion = ComputeCompletion(gt_stamps, e.matches.gt_t_ns, options.completion_max_gap_s);
  SEMSLAM_RETURN_IF_ERROR(CheckMetricsFinite(e, est_name));
  return e;
}

Status RunsOptions::Check() const {
  if (!(success_threshold_m >= 0)) return InvalidArgument("success_threshold must be >= 0 m (0 = none)");
  if (!(min_completion >= 0 && min_completion <= 1)) return InvalidArgument("min_completion must be in [0, 1]");
  return Status::Ok();
}

RunsSummary SummarizeRuns(std::vector<RunOutcome> runs, const RunsOptions& options) {
  RunsSummary s;
  std::vector<double> rmse;
  for (auto& r : runs) {
    if (r.evaluated) {
      rmse.push_back(r.ate_rmse_m);
      r.success = (options.success_threshold_m <= 0 || r.ate_rmse_m <= options.success_threshold_m) &&
                  r.completion >= options.min_completion;
      if (!r.success && r.failure.empty()) {
        r.failure = r.completion < options.min_completion
                        ? "completion " + Fixed(r.completion, 3) + " < " + Fixed(options.min_completion, 3)
                        : "ATE RMSE " + Fixed(r.ate_rmse_m, 4) + " m > " + Fixed(options.success_threshold_m, 4) + " m";
      }
    } else {
      r.success = false;
    }
    if (r.success) ++s.successes;
  }
  s.success_rate = runs.empty() ? 0.0 : static_cast<double>(s.successes) / static_cast<double>(runs.size());
  s.ate_rmse_m = ComputeBoxplotStats(rmse);
  s.runs = std::move(runs);
  return s;
}

Status EvalAteOptions::Check() const {
  if (gt_path.empty()) return InvalidArgument("--gt is required");
  if (est_paths.empty() && run_paths.empty()) return InvalidArgument("give at least one --est or --runs");
  if (out_dir.empty()) return InvalidArgument("--out is required");
  if (!est_names.empty() && est_names.size() != est_paths.size())
    return InvalidArgument("--names needs one label per --est (" + std::to_string(est_paths.size()) + "), got " +
                           std::to_string(est_names.size()));
  if (duplicate_stamps != "error" && duplicate_stamps != "first" && duplicate_stamps != "last")
    return InvalidArgument("--duplicate_stamps must be error, first or last");
  SEMSLAM_RETURN_IF_ERROR(CheckFormats(table_formats));
  SEMSLAM_RETURN_IF_ERROR(runs.Check());
  return evaluation.Check();
}

namespace {

// Every --est trajectory evaluated against gt, each under a unique name.
Status EvaluateEstimates(const EvalAteOptions& options, const Trajectory& gt, EvalAteSummary* summary) {
  const std::string gt_name = options.gt_path.string();
  std::set<std::string> used_names;
  for (size_t k = 0; k < options.est_paths.size(); ++k) {
    const fs::path& p = options.est_paths[k];
    SEMSLAM_ASSIGN_OR_RETURN(const Trajectory est,
                             LoadTrajectory(p, options.est_format, options.est_times, options.duplicate_stamps));
    std::string name = options.est_names.empty() ? p.stem().string() : options.est_names[k];
    for (int n = 2; used_names.count(name); ++n) name = p.stem().string() + "_" + std::to_string(n);
    used_names.insert(name);
    SEMSLAM_ASSIGN_OR_RETURN(TrajectoryEvaluation e,
                             EvaluateTrajectory(gt, est, options.evaluation, gt_name, p.string()));
    e.name = name;
    summary->estimates.push_back(std::move(e));
  }
  return Status::Ok();
}

// The --runs trajectories: one that cannot be read or evaluated is a failed run, not an error.
RunsSummary EvaluateRuns(const EvalAteOptions& options, const Trajectory& gt) {
  const std::string gt_name = options.gt_path.string();
  std::vector<RunOutcome> outcomes;
  for (const auto& p : options.run_paths) {
    RunOutcome r;
    r.path = p.string();
    auto est = LoadTrajectory(p, options.est_format, options.est_times, options.duplicate_stamps);
    if (!est.ok()) {
      r.failure = est.status().message();
    } else {
      auto e = EvaluateTrajectory(gt, *est, options.evaluation, gt_name, p.string());
      if (!e.ok()) {
        r.failure = e.status().message();
      } else {
        r.evaluated = true;
        r.ate_rmse_m = e->ate.translation_m.rmse;
        r.completion = e->completion.time_fraction;
      }
    }
    outcomes.push_back(std::move(r));
  }
  return SummarizeRuns(std::move(outcomes), options.runs);
}

json RunsJson(const RunsSummary& rs, const EvalAteOptions& options) {
  json runs = json::array();
  for (const auto& r : rs.runs)
    runs.push_back({{"path", r.path},
                    {"evaluated", r.evaluated},
                    {"success", r.success},
                    {"failure", r.failure},
                    {"ate_rmse_m", r.ate_rmse_m},
                    {"completion", r.completion}});
  return json{{"count", rs.runs.size()},
              {"successes", rs.successes},
              {"success_rate", rs.success_rate},
              {"success_threshold_m", options.runs.success_threshold_m},
              {"min_completion", options.runs.min_completion},
              {"ate_rmse_m", BoxJson(rs.ate_rmse_m)},
              {"runs", runs}};
}

// results.json: the GT, the association, every estimate (the first one also at the top level)
// and the runs.
json ResultsJson(const EvalAteOptions& options, const Trajectory& gt, const std::string& sequence,
                 const EvalAteSummary& summary, const json& estimates) {
  json results;
  results["tool"] = "eval_ate";
  results["sequence"] = sequence;
  results["gt"] = json{{"path", options.gt_path.string()},
                       {"poses", gt.size()},
                       {"start_s", gt.empty() ? 0.0 : NsToSeconds(gt.start_ns())},
                       {"end_s", gt.empty() ? 0.0 : NsToSeconds(gt.end_ns())},
                       {"path_length_m", gt.PathLength()}};
  const auto& ao = options.evaluation.association;
  results["association"] = json{{"max_diff_s", ao.max_diff_s},
                                {"offset_s", ao.offset_s},
                                {"arithmetic", StampArithmeticName(ao.arithmetic)},
                                {"interpolate_gt", ao.interpolate_gt}};
  if (!summary.estimates.empty()) {
    // The first estimate's results at the top level (ate.rmse, ate.pairs, scale, alignment, ...).
    for (auto& [key, value] : estimates[0].items())
      if (key != "path") results[key] = value;
  }
  results["estimates"] = estimates;
  if (summary.runs) results["runs"] = RunsJson(*summary.runs, options);
  return results;
}

// The estimates were checked one by one (EvaluateTrajectory); this catches what the whole report
// adds: the GT's own figures (path length) and the --runs statistics.
Status CheckResultsFinite(const EvalAteOptions& options, const json& results) {
  const auto bad = internal::FirstNonFinite(results);
  if (!bad) return Status::Ok();
  const std::string what = bad->key.rfind("runs", 0) == 0 ? std::string("the --runs summary") : options.gt_path.string();
  return InvalidArgument(what + ": " + bad->key + " is " + internal::NonFiniteName(bad->value) +
                         " (values too large for double precision); no report is written");
}

// plots/*.svg by file name (none without estimates or with write_plots off).
std::map<std::string, std::string> MakePlots(const EvalAteOptions& options, const Trajectory& gt,
                                             const EvalAteSummary& summary) {
  std::map<std::string, std::string> plots;
  if (!options.write_plots || summary.estimates.empty()) return plots;
  std::vector<SvgSeries> top;
  SvgSeries gt_series{"ground truth", {}, "#000000", true};
  gt_series.points.reserve(gt.size());
  for (const auto& p : gt.poses()) gt_series.points.emplace_back(p.translation.x(), p.translation.y());
  top.push_back(std::move(gt_series));
  std::vector<SvgSeries> over_time;
  std::vector<SvgBox> boxes;
  const double t0 = gt.empty() ? 0.0 : NsToSeconds(gt.start_ns());
  for (const auto& e : summary.estimates) {
    SvgSeries s{e.name, {}, "", false}, t{e.name, {}, "", false};
    for (size_t i = 0; i < e.est_aligned.size(); ++i) {
      s.points.emplace_back(e.est_aligned[i].translation.x(), e.est_aligned[i].translation.y());
      t.points.emplace_back(NsToSeconds(e.matches.gt_t_ns[i]) - t0, e.ate.translation_errors_m[i]);
    }
    top.push_back(std::move(s));
    over_time.push_back(std::move(t));
    for (const auto& r : e.relative)
      boxes.push_back({Fixed(r.percentage, 0) + "% (" + Fixed(r.length_m, 1) + " m)", e.name, r.translation_m});
  }
  // Palette offsets: the GT takes black, estimates follow in both charts.
  plots["top_view.svg"] = SvgLineChart(
      "Top view (x-y), aligned (" + std::string(AlignmentMethodName(options.evaluation.alignment.method)) + ")",
      "x [m]", "y [m]", top, true);
  plots["ate_over_time.svg"] =
      SvgLineChart("ATE translation error over time", "t - t0 [s]", "error [m]", over_time, false);
  plots["relative_error_boxplot.svg"] =
      SvgBoxplotChart("Relative translation error per sub-trajectory length", "error [m]", boxes);
  return plots;
}

// results.json, the tables, aligned/<name>.txt and plots/ under out_dir; appends to summary->written.
Status WriteEvalAteOutputs(const EvalAteOptions& options, const io::ResultTable& table,
                           const std::map<std::string, std::string>& plots, EvalAteSummary* summary) {
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(options.out_dir));
  const fs::path rp = options.out_dir / "results.json";
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(rp, summary->results_json));
  summary->written.push_back(rp);
  SEMSLAM_RETURN_IF_ERROR(WriteTables(table, options.out_dir, "results", options.table_formats, &summary->written));
  if (options.write_aligned) {
    const fs::path dir = options.out_dir / "aligned";
    if (!summary->estimates.empty()) SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(dir));
    for (const auto& e : summary->estimates) {
      Trajectory t;
      for (size_t i = 0; i < e.est_aligned.size(); ++i)
        SEMSLAM_RETURN_IF_ERROR(t.Append(e.matches.est_t_ns[i], e.est_aligned[i]));
      const fs::path p = dir / (SafeName(e.name) + ".txt");
      SEMSLAM_RETURN_IF_ERROR(io::WriteTrajectory(p, t));
      summary->written.push_back(p);
    }
  }
  if (!plots.empty()) {
    const fs::path dir = options.out_dir / "plots";
    SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(dir));
    for (const auto& [name, svg] : plots) {
      SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / name, svg));
      summary->written.push_back(dir / name);
    }
  }
  return Status::Ok();
}

}  // namespace

Expected<EvalAteSummary> RunEvalAte(const EvalAteOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  EvalAteSummary summary;
  // 1. Read everything and evaluate in memory: no file is written before all inputs passed.
  Trajectory gt;
  if (options.gt_loader) {
    SEMSLAM_ASSIGN_OR_RETURN(gt, options.gt_loader(options.gt_path));
  } else {
    SEMSLAM_ASSIGN_OR_RETURN(
        gt, LoadTrajectory(options.gt_path, options.gt_format, options.gt_times, options.duplicate_stamps));
  }
  summary.gt_poses = gt.size();
  const std::string sequence = options.sequence.empty() ? options.gt_path.stem().string() : options.sequence;
  SEMSLAM_RETURN_IF_ERROR(EvaluateEstimates(options, gt, &summary));
  if (!options.run_paths.empty()) summary.runs = EvaluateRuns(options, gt);

  // 2. Build the report in memory.
  json estimates = json::array();
  for (size_t k = 0; k < summary.estimates.size(); ++k)
    estimates.push_back(EvaluationJson(summary.estimates[k], options.est_paths[k].string()));
  io::ResultTable table(TableColumns());
  table.title = "eval_ate: " + sequence;
  table.set_precision(4);
  for (const auto& e : estimates) SEMSLAM_RETURN_IF_ERROR(table.AddRow(RowFromJson(e, sequence)));
  const json results = ResultsJson(options, gt, sequence, summary, estimates);
  SEMSLAM_RETURN_IF_ERROR(CheckResultsFinite(options, results));
  summary.results_json = results.dump(2) + "\n";
  const std::map<std::string, std::string> plots = MakePlots(options, gt, summary);

  // 3. Write.
  SEMSLAM_RETURN_IF_ERROR(WriteEvalAteOutputs(options, table, plots, &summary));
  return summary;
}

Status CompareOptions::Check() const {
  if (result_paths.empty()) return InvalidArgument("--compare needs at least one results.json");
  if (out_dir.empty()) return InvalidArgument("--out is required");
  return CheckFormats(table_formats);
}

Expected<CompareSummary> RunCompare(const CompareOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  io::ResultTable table(TableColumns());
  table.title = "eval_ate --compare";
  std::vector<std::string> methods, sequences;
  std::map<std::pair<std::string, std::string>, double> ate;
  CompareSummary summary;
  for (fs::path p : options.result_paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) p /= "results.json";
    SEMSLAM_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(p));
    json j;
    try {
      j = json::parse(text);
    } catch (const std::exception& e) {
      return ParseError(p.string(), 0, std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object() || !j.contains("estimates") || !j["estimates"].is_array())
      return ParseError(p.string(), 0, "not an eval_ate results.json (no \"estimates\" array)");
    const std::string seq = j.value("sequence", p.parent_path().filename().string());
    if (std::find(sequences.begin(), sequences.end(), seq) == sequences.end()) sequences.push_back(seq);
    for (const auto& e : j["estimates"]) {
      SEMSLAM_RETURN_IF_ERROR(table.AddRow(RowFromJson(e, seq)));
      ++summary.rows;
      const std::string m = e.value("name", std::string("?"));
      if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
      bool found = false;
      const double v = Get(e, {"ate", "rmse"}, &found);
      if (found) ate[{m, seq}] = v;
    }
  }
  std::vector<std::string> pivot_cols{"method"};
  for (const auto& s : sequences) pivot_cols.push_back(s);
  io::ResultTable pivot(pivot_cols);
  pivot.title = "ATE RMSE [m]";
  for (const auto& m : methods) {
    std::vector<io::TableCell> row{m};
    for (const auto& s : sequences) {
      auto it = ate.find({m, s});
      row.push_back(it == ate.end() ? io::TableCell(std::monostate{}) : io::TableCell(it->second));
    }
    SEMSLAM_RETURN_IF_ERROR(pivot.AddRow(row));
  }
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(options.out_dir));
  SEMSLAM_RETURN_IF_ERROR(WriteTables(table, options.out_dir, "compare", options.table_formats, &summary.written));
  SEMSLAM_RETURN_IF_ERROR(
      WriteTables(pivot, options.out_dir, "compare_ate_rmse", options.table_formats, &summary.written));
  return summary;
}

}  // namespace semslam::eval
