#include "semslam/eval/trajectory_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <tuple>
#include <sstream>

#include <nlohmann/json.hpp>

#include "json_finite.h"
#include "semslam/core/file_util.h"
#include "semslam/core/logging.h"
#include "semslam/io/table.h"
#include "semslam/io/table_regression.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/io/transform_io.h"
#include "number_text.h"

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
  if (e.vertical_tilt_deg) j["alignment"]["vertical_tilt_deg"] = *e.vertical_tilt_deg;
  if (e.rpe) {
    j["rpe"] = json{{"translation_m", StatsJson(e.rpe->translation_m)},
                    {"rotation_deg", StatsJson(e.rpe->rotation_deg)},
                    {"pairs", e.rpe->pairs.size()}};
  } else {
    j["rpe"] = json{{"note", e.rpe_note}};
  }
  if (e.rpe_options) {
    j["rpe"]["delta"] = e.rpe_options->delta;
    j["rpe"]["delta_unit"] = DeltaUnitName(e.rpe_options->unit);
    j["rpe"]["all_pairs"] = e.rpe_options->all_pairs;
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

// " [per 1 f]": the RPE delta and unit of a results.json estimate ("" when it has none).
std::string RpeLabel(const json& e) {
  if (!e.contains("rpe") || !e["rpe"].is_object()) return "";
  const json& r = e["rpe"];
  if (!r.contains("delta") || !r["delta"].is_number() || !r.contains("delta_unit") || !r["delta_unit"].is_string())
    return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g", r["delta"].get<double>());
  return std::string(" [per ") + buf + " " + r["delta_unit"].get<std::string>() + "]";
}

// The table's columns: one pair of RPE columns per RPE delta (label from RpeLabel) and, with
// --runs, the run outcome.
std::vector<std::string> TableColumns(std::vector<std::string> rpe_labels, bool with_runs = false) {
  if (rpe_labels.empty()) rpe_labels.push_back("");
  std::vector<std::string> c = {"method",    "sequence",   "align",     "pairs",     "ate_rmse_m",       "ate_mean_m",
                                "ate_median_m", "ate_std_m", "ate_max_m", "ate_rot_rmse_deg", "scale"};
  for (const auto& l : rpe_labels) {
    c.push_back("rpe_trans_rmse_m" + l);
    c.push_back("rpe_rot_rmse_deg" + l);
  }
  for (const char* k : {"kitti_t_err_pct", "kitti_r_err_deg_per_100m", "completion_time", "completion_poses"})
    c.push_back(k);
  if (with_runs) {
    c.push_back("run_success");
    c.push_back("run_failure");
  }
  return c;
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

std::vector<io::TableCell> RowFromJson(const json& e, const std::string& sequence,
                                       std::vector<std::string> rpe_labels) {
  if (rpe_labels.empty()) rpe_labels.push_back("");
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
  const std::string label = RpeLabel(e);
  for (const auto& l : rpe_labels) {
    row.push_back(l == label ? num({"rpe", "translation_m", "rmse"}) : io::TableCell(std::monostate{}));
    row.push_back(l == label ? num({"rpe", "rotation_deg", "rmse"}) : io::TableCell(std::monostate{}));
  }
  const double segs = Get(e, {"kitti", "segments"}, &found);
  if (found && segs > 0) {
    row.push_back(num({"kitti", "t_err_percent"}));
    row.push_back(num({"kitti", "r_err_deg_per_100m"}));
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

std::string FolderNameOf(const fs::path& results_json) {
  std::error_code ec;
  const fs::path a = fs::absolute(results_json, ec).lexically_normal();
  return (ec ? results_json : a).parent_path().filename().string();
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

// posyaw rotates about z only: warn when the estimate's z axis is not the GT's (gravity).
void CheckPosYawTilt(const std::string& est_name, TrajectoryEvaluation* e) {
  const auto tilt = VerticalTiltDeg(e->matches.gt, e->matches.est);
  if (!tilt.ok()) return;
  e->vertical_tilt_deg = *tilt;
  if (*tilt <= kPosYawMaxTiltDeg) return;
  e->warnings.push_back(est_name + ": --align posyaw rotates about the vertical axis z only, but the best-fit Sim(3) "
                        "tilts the estimate's z axis by " + internal::FixedText(*tilt, 1) + " deg (> " +
                        internal::FixedText(kPosYawMaxTiltDeg, 0) +
                        " deg) from the GT's: its vertical axis is not gravity (e.g. a world frame that is the first "
                        "camera); use --align se3 or --align sim3");
}

// A large rotation error that is nearly the same at every pose: the estimate and the GT describe
// different bodies (IMU vs camera), which no alignment of the world frames can remove.
void CheckRotationOffset(const std::string& est_name, TrajectoryEvaluation* e) {
  if (e->ate.rotation_errors_deg.size() < 3) return;
  const BoxplotStats b = ComputeBoxplotStats(e->ate.rotation_errors_deg);
  const double iqr = b.q3 - b.q1;
  if (!(b.median > kRotationOffsetMinMedianDeg) || !(iqr < std::max(kRotationOffsetMaxIqrDeg, 0.1 * b.median))) return;
  e->warnings.push_back(est_name + ": the rotation error after alignment is " + internal::FixedText(b.median, 1) +
                        " deg at almost every pose (median; interquartile range " + internal::FixedText(iqr, 2) +
                        " deg): a constant rotation offset, most likely an estimate of the IMU/body frame against a "
                        "camera-frame GT or the reverse (a dataset folder as --gt gives the camera frame: try "
                        "--gt_frame body; for files, convert one side with the body-camera extrinsic T_BS)");
}

}  // namespace

std::string AlignmentFileText(const TrajectoryEvaluation& e, const std::string& est_path) {
  char scale[64];
  std::snprintf(scale, sizeof(scale), "%.17g", e.alignment.scale());
  const std::string comment =
      "eval_ate alignment gt_from_est: 4x4 row-major, p_gt = A * p_est, top-left 3x3 = scale * R\n"
      "estimate " + e.name + (est_path.empty() ? std::string() : " (" + est_path + ")") + "\n" +
      "method " + AlignmentMethodName(e.alignment.method) + ", scale " + scale + ", pairs " +
      std::to_string(e.alignment.pairs_used);
  return io::FormatTransformFile(e.alignment.gt_from_est, comment);
}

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
  if (options.alignment.method == AlignmentMethod::kPosYaw) CheckPosYawTilt(est_name, &e);
  e.ate = ComputeAte(e.matches.gt, e.est_aligned);
  CheckRotationOffset(est_name, &e);
  if (options.compute_rpe) {
    e.rpe_options = options.rpe;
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

TrajectoryInfo ComputeTrajectoryInfo(const Trajectory& trajectory) {
  TrajectoryInfo info;
  info.poses = trajectory.size();
  if (trajectory.empty()) return info;
  info.start_s = NsToSeconds(trajectory.start_ns());
  info.end_s = NsToSeconds(trajectory.end_ns());
  info.duration_s = NsToSeconds(trajectory.end_ns() - trajectory.start_ns());
  info.path_length_m = trajectory.PathLength();
  info.start_position = trajectory.pose(0).translation;
  info.end_position = trajectory.pose(trajectory.size() - 1).translation;
  if (info.duration_s > 0) info.mean_speed_m_s = info.path_length_m / info.duration_s;
  for (size_t i = 1; i < trajectory.size(); ++i) {
    const double dt = NsToSeconds(trajectory.stamp(i) - trajectory.stamp(i - 1));
    const double d = (trajectory.pose(i).translation - trajectory.pose(i - 1).translation).norm();
    if (dt > 0) info.max_speed_m_s = std::max(info.max_speed_m_s, d / dt);
  }
  return info;
}

Status RunsOptions::Check() const {
  if (!(success_threshold_m >= 0)) return InvalidArgument("success_threshold must be >= 0 m (0 = none)");
  if (!(min_completion >= 0 && min_completion <= 1)) return InvalidArgument("min_completion must be in [0, 1]");
  if (completion_span != "runs" && completion_span != "gt")
    return InvalidArgument("--completion_span must be runs or gt, got '" + completion_span + "'");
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
                        ? "completion " + internal::FixedText(r.completion, 3) + " < " + internal::FixedText(options.min_completion, 3)
                        : "ATE RMSE " + internal::FixedText(r.ate_rmse_m, 4) + " m > " + internal::FixedText(options.success_threshold_m, 4) + " m";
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
  if (gt_path.empty() && !run_paths.empty())
    return InvalidArgument("--runs needs --gt (the ground truth the runs are scored against)");
  if (gt_path.empty() && est_paths.empty())
    return InvalidArgument("--gt is required (or --est files alone: plots and a table of them, no ground truth)");
  if (est_paths.empty() && run_paths.empty()) return InvalidArgument("give at least one --est or --runs");
  if (out_dir.empty()) return InvalidArgument("--out is required");
  if (!est_names.empty() && est_names.size() != est_paths.size())
    return InvalidArgument("--names needs one label per --est (" + std::to_string(est_paths.size()) + "), got " +
                           std::to_string(est_names.size()));
  if (duplicate_stamps != "error" && duplicate_stamps != "first" && duplicate_stamps != "last")
    return InvalidArgument("--duplicate_stamps must be error, first or last");
  if (plot_plane != "auto" && plot_plane != "xy" && plot_plane != "xz" && plot_plane != "yz")
    return InvalidArgument("--plot_plane must be auto, xy, xz or yz, got '" + plot_plane + "'");
  if (gt_frame != "camera" && gt_frame != "body")
    return InvalidArgument("--gt_frame must be camera or body, got '" + gt_frame + "'");
  SEMSLAM_RETURN_IF_ERROR(CheckFormats(table_formats));
  SEMSLAM_RETURN_IF_ERROR(runs.Check());
  return evaluation.Check();
}

namespace {

// The table name of every --est: --names, else DefaultMethodName, made unique.
std::vector<std::string> EstimateNames(const EvalAteOptions& options) {
  std::set<std::string> used_names;
  std::vector<std::string> names;
  for (size_t k = 0; k < options.est_paths.size(); ++k) {
    const fs::path& p = options.est_paths[k];
    const std::string base = options.est_names.empty() ? DefaultMethodName(p) : options.est_names[k];
    std::string name = base;
    // Two estimates of one tool: the later one also names its run folder.
    if (used_names.count(name) && options.est_names.empty())
      name = base + "_" + fs::absolute(p).lexically_normal().parent_path().filename().string();
    for (int n = 2; used_names.count(name); ++n) name = base + "_" + std::to_string(n);
    used_names.insert(name);
    names.push_back(name);
  }
  return names;
}

// Every --est trajectory evaluated against gt, each under a unique name.
Status EvaluateEstimates(const EvalAteOptions& options, const Trajectory& gt, EvalAteSummary* summary) {
  const std::string gt_name = options.gt_path.string();
  const std::vector<std::string> names = EstimateNames(options);
  for (size_t k = 0; k < options.est_paths.size(); ++k) {
    const fs::path& p = options.est_paths[k];
    SEMSLAM_ASSIGN_OR_RETURN(const Trajectory est,
                             LoadTrajectory(p, options.est_format, options.est_times, options.duplicate_stamps));
    SEMSLAM_ASSIGN_OR_RETURN(TrajectoryEvaluation e,
                             EvaluateTrajectory(gt, est, options.evaluation, gt_name, p.string()));
    e.name = names[k];
    for (const auto& w : e.warnings) {
      SEMSLAM_LOG_WARN("{}", w);
      summary->warnings.push_back(w);
    }
    summary->estimates.push_back(std::move(e));
  }
  return Status::Ok();
}

// Table labels of the --runs entries: DefaultMethodName, numbered when several share one.
std::vector<std::string> RunNames(const std::vector<fs::path>& paths) {
  std::vector<std::string> names;
  for (const auto& p : paths) names.push_back(DefaultMethodName(p));
  std::vector<std::string> out = names;
  for (size_t k = 0; k < names.size(); ++k)
    if (std::count(names.begin(), names.end(), names[k]) > 1) out[k] = names[k] + " #" + std::to_string(k + 1);
  return out;
}

// completion_span "runs": every evaluated run's completion over the GT between the earliest and
// the latest paired stamp of all evaluated runs.
void CompletionOverRunSpan(const EvalAteOptions& options, const Trajectory& gt, EvalAteSummary* summary) {
  int64_t lo = std::numeric_limits<int64_t>::max(), hi = std::numeric_limits<int64_t>::min();
  for (const auto& e : summary->run_evaluations) {
    if (!e || e->matches.gt_t_ns.empty()) continue;
    lo = std::min(lo, e->matches.gt_t_ns.front());
    hi = std::max(hi, e->matches.gt_t_ns.back());
  }
  if (lo > hi) return;
  std::vector<int64_t> stamps;
  for (int64_t t : gt.stamps())
    if (t >= lo && t <= hi) stamps.push_back(t);
  for (auto& e : summary->run_evaluations)
    if (e) e->completion = ComputeCompletion(stamps, e->matches.gt_t_ns, options.evaluation.completion_max_gap_s);
  summary->runs->completion_start_s = NsToSeconds(lo);
  summary->runs->completion_end_s = NsToSeconds(hi);
}

// The --runs trajectories: one that cannot be read or evaluated is a failed run, not an error.
void EvaluateRuns(const EvalAteOptions& options, const Trajectory& gt, EvalAteSummary* summary) {
  const std::string gt_name = options.gt_path.string();
  const std::vector<std::string> names = RunNames(options.run_paths);
  std::vector<RunOutcome> outcomes;
  for (size_t k = 0; k < options.run_paths.size(); ++k) {
    const fs::path& p = options.run_paths[k];
    RunOutcome r;
    r.path = p.string();
    r.name = names[k];
    std::optional<TrajectoryEvaluation> ev;
    auto est = LoadTrajectory(p, options.est_format, options.est_times, options.duplicate_stamps);
    if (!est.ok()) {
      r.failure = est.status().message();
    } else {
      auto e = EvaluateTrajectory(gt, *est, options.evaluation, gt_name, p.string());
      if (!e.ok()) {
        r.failure = e.status().message();
      } else {
        r.evaluated = true;
        e->name = r.name;
        for (const auto& w : e->warnings) {
          SEMSLAM_LOG_WARN("{}", w);
          summary->warnings.push_back(w);
        }
        ev = std::move(e).value();
      }
    }
    outcomes.push_back(std::move(r));
    summary->run_evaluations.push_back(std::move(ev));
  }
  summary->runs = RunsSummary{};
  if (options.runs.completion_span == "runs") CompletionOverRunSpan(options, gt, summary);
  for (size_t k = 0; k < outcomes.size(); ++k) {
    const auto& e = summary->run_evaluations[k];
    if (!e) continue;
    outcomes[k].ate_rmse_m = e->ate.translation_m.rmse;
    outcomes[k].completion = e->completion.time_fraction;
  }
  const double start = summary->runs->completion_start_s, end = summary->runs->completion_end_s;
  summary->runs = SummarizeRuns(std::move(outcomes), options.runs);
  summary->runs->completion_start_s = start;
  summary->runs->completion_end_s = end;
}

json RunsJson(const RunsSummary& rs, const EvalAteOptions& options) {
  json runs = json::array();
  for (const auto& r : rs.runs)
    runs.push_back({{"path", r.path},
                    {"name", r.name},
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
              {"completion_span", options.runs.completion_span},
              {"completion_start_s", rs.completion_start_s},
              {"completion_end_s", rs.completion_end_s},
              {"ate_rmse_m", BoxJson(rs.ate_rmse_m)},
              {"runs", runs}};
}

// results.{md,csv,tex} and results_table.json: a row per estimate, then with --runs a row per run
// with its outcome (run_success, run_failure).
Expected<io::ResultTable> ResultsTable(const EvalAteOptions& options, const std::string& sequence,
                                       const EvalAteSummary& summary, const json& estimates) {
  const auto& ev = options.evaluation;
  const std::string label =
      ev.compute_rpe
          ? RpeLabel(json{{"rpe", {{"delta", ev.rpe.delta}, {"delta_unit", DeltaUnitName(ev.rpe.unit)}}}})
          : std::string();
  const bool with_runs = summary.runs.has_value();
  io::ResultTable table(TableColumns({label}, with_runs));
  table.title = "eval_ate: " + sequence;
  table.set_precision(4);
  for (const auto& e : estimates) {
    std::vector<io::TableCell> row = RowFromJson(e, sequence, {label});
    if (with_runs) row.resize(row.size() + 2, io::TableCell(std::monostate{}));
    SEMSLAM_RETURN_IF_ERROR(table.AddRow(std::move(row)));
  }
  if (!with_runs) return table;
  for (size_t k = 0; k < summary.runs->runs.size(); ++k) {
    const RunOutcome& r = summary.runs->runs[k];
    const auto& e = summary.run_evaluations[k];
    std::vector<io::TableCell> row;
    if (e) {
      row = RowFromJson(EvaluationJson(*e, r.path), sequence, {label});
    } else {
      row = {r.name, sequence, std::string(AlignmentMethodName(ev.alignment.method))};
      row.resize(table.columns().size() - 2, io::TableCell(std::monostate{}));
    }
    row.emplace_back(std::string(r.success ? "yes" : "no"));
    row.emplace_back(r.failure);
    SEMSLAM_RETURN_IF_ERROR(table.AddRow(std::move(row)));
  }
  return table;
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
  if (options.gt_loader) results["gt"]["frame"] = options.gt_frame;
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

// alignment.txt (the first estimate's gt_from_est) and alignments/<name>.txt (every estimate's).
Status WriteAlignmentFiles(const EvalAteOptions& options, EvalAteSummary* summary) {
  if (summary->estimates.empty()) return Status::Ok();
  const fs::path dir = options.out_dir / "alignments";
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(dir));
  for (size_t k = 0; k < summary->estimates.size(); ++k) {
    const auto& e = summary->estimates[k];
    const std::string text = AlignmentFileText(e, options.est_paths[k].string());
    const fs::path p = dir / (SafeName(e.name) + ".txt");
    SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(p, text));
    summary->written.push_back(p);
    if (k == 0) {
      SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(options.out_dir / "alignment.txt", text));
      summary->written.push_back(options.out_dir / "alignment.txt");
    }
  }
  return Status::Ok();
}

// results.json, the tables, alignment files, aligned trajectories and plots/ under out_dir;
// appends to summary->written.
Status WriteEvalAteOutputs(const EvalAteOptions& options, const io::ResultTable& table,
                           const std::map<std::string, std::string>& plots, EvalAteSummary* summary) {
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(options.out_dir));
  const fs::path rp = options.out_dir / "results.json";
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(rp, summary->results_json));
  summary->written.push_back(rp);
  SEMSLAM_RETURN_IF_ERROR(WriteTables(table, options.out_dir, "results", options.table_formats, &summary->written));
  SEMSLAM_RETURN_IF_ERROR(WriteAlignmentFiles(options, summary));
  if (options.write_aligned) {
    const fs::path dir = options.out_dir / "aligned";
    if (!summary->estimates.empty()) SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(dir));
    for (size_t k = 0; k < summary->estimates.size(); ++k) {
      const auto& e = summary->estimates[k];
      Trajectory t;
      for (size_t i = 0; i < e.est_aligned.size(); ++i)
        SEMSLAM_RETURN_IF_ERROR(t.Append(e.matches.est_t_ns[i], e.est_aligned[i]));
      // aligned.txt: the first estimate under a name that does not depend on --names.
      for (const fs::path& p : k == 0 ? std::vector<fs::path>{dir / (SafeName(e.name) + ".txt"),
                                                              options.out_dir / "aligned.txt"}
                                      : std::vector<fs::path>{dir / (SafeName(e.name) + ".txt")}) {
        SEMSLAM_RETURN_IF_ERROR(io::WriteTrajectory(p, t));
        summary->written.push_back(p);
      }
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

json TrajectoryInfoJson(const TrajectoryInfo& t) {
  return json{{"name", t.name},
              {"path", t.path},
              {"poses", t.poses},
              {"start_s", t.start_s},
              {"end_s", t.end_s},
              {"duration_s", t.duration_s},
              {"path_length_m", t.path_length_m},
              {"mean_speed_m_s", t.mean_speed_m_s},
              {"max_speed_m_s", t.max_speed_m_s},
              {"start_position", {t.start_position.x(), t.start_position.y(), t.start_position.z()}},
              {"end_position", {t.end_position.x(), t.end_position.y(), t.end_position.z()}}};
}

// eval_ate without --gt: every --est read through the one trajectory codec, summarized and
// plotted (evo_traj); nothing is evaluated. Reads all first, then writes.
Expected<EvalAteSummary> RunTrajectoriesOnly(const EvalAteOptions& options) {
  EvalAteSummary summary;
  const std::vector<std::string> names = EstimateNames(options);
  std::vector<Trajectory> trajectories;
  json list = json::array();
  io::ResultTable table({"name", "poses", "t_start_s", "t_end_s", "duration_s", "path_length_m", "mean_speed_m_s",
                         "max_speed_m_s"});
  table.title = "eval_ate: trajectories";
  table.set_precision(4);
  for (size_t k = 0; k < options.est_paths.size(); ++k) {
    const fs::path& p = options.est_paths[k];
    SEMSLAM_ASSIGN_OR_RETURN(Trajectory t,
                             LoadTrajectory(p, options.est_format, options.est_times, options.duplicate_stamps));
    TrajectoryInfo info = ComputeTrajectoryInfo(t);
    info.name = names[k];
    info.path = p.string();
    list.push_back(TrajectoryInfoJson(info));
    SEMSLAM_RETURN_IF_ERROR(table.AddRow({info.name, static_cast<int64_t>(info.poses), info.start_s, info.end_s,
                                          info.duration_s, info.path_length_m, info.mean_speed_m_s,
                                          info.max_speed_m_s}));
    summary.trajectories.push_back(std::move(info));
    trajectories.push_back(std::move(t));
  }
  const json results{{"tool", "eval_ate"}, {"mode", "trajectories"}, {"trajectories", list}};
  if (const auto bad = internal::FirstNonFinite(results))
    return InvalidArgument("trajectories: " + bad->key + " is " + internal::NonFiniteName(bad->value));
  summary.results_json = results.dump(2) + "\n";
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(options.out_dir));
  const fs::path jp = options.out_dir / "trajectories.json";
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(jp, summary.results_json));
  summary.written.push_back(jp);
  SEMSLAM_RETURN_IF_ERROR(WriteTables(table, options.out_dir, "trajectories", options.table_formats, &summary.written));
  if (options.write_plots) {
    const fs::path dir = options.out_dir / "plots";
    SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(dir));
    for (const auto& [name, svg] : MakeTrajectoryOnlyPlots(options.plot_plane, names, trajectories)) {
      SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / name, svg));
      summary.written.push_back(dir / name);
    }
  }
  return summary;
}

}  // namespace

Expected<EvalAteSummary> RunEvalAte(const EvalAteOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  if (options.gt_path.empty()) return RunTrajectoriesOnly(options);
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
  const std::string sequence = DefaultSequenceName(options);
  SEMSLAM_RETURN_IF_ERROR(EvaluateEstimates(options, gt, &summary));
  if (!options.run_paths.empty()) EvaluateRuns(options, gt, &summary);

  // 2. Build the report in memory.
  json estimates = json::array();
  for (size_t k = 0; k < summary.estimates.size(); ++k)
    estimates.push_back(EvaluationJson(summary.estimates[k], options.est_paths[k].string()));
  SEMSLAM_ASSIGN_OR_RETURN(const io::ResultTable table, ResultsTable(options, sequence, summary, estimates));
  const json results = ResultsJson(options, gt, sequence, summary, estimates);
  SEMSLAM_RETURN_IF_ERROR(CheckResultsFinite(options, results));
  summary.results_json = results.dump(2) + "\n";
  std::map<std::string, std::string> plots =
      options.write_plots ? MakeTrajectoryPlots(options, gt, summary.estimates) : std::map<std::string, std::string>{};
  if (options.write_plots && summary.runs && summary.runs->ate_rmse_m.count > 0) {
    const RunsSummary& rs = *summary.runs;
    plots["runs_ate_rmse_boxplot.svg"] = SvgBoxplotChart(
        "ATE RMSE over " + std::to_string(rs.runs.size()) + " runs (" + std::to_string(rs.successes) + " successful)",
        "ATE RMSE [m]", {{sequence, "evaluated runs (" + std::to_string(rs.ate_rmse_m.count) + ")", rs.ate_rmse_m}},
        "sequence");
  }

  // 3. Write.
  SEMSLAM_RETURN_IF_ERROR(WriteEvalAteOutputs(options, table, plots, &summary));
  return summary;
}

Status CompareOptions::Check() const {
  if (result_paths.empty()) return InvalidArgument("--compare needs at least one results.json");
  if (out_dir.empty()) return InvalidArgument("--out is required");
  if (!std::isfinite(max_regression_pct) || max_regression_pct < 0)
    return InvalidArgument("--max_regression must be a percentage >= 0, got " + std::to_string(max_regression_pct));
  return CheckFormats(table_formats);
}

namespace {

constexpr double kCompareNaN = std::numeric_limits<double>::quiet_NaN();

struct CompareInput {
  fs::path path;
  std::string sequence;
  json estimates;
};

Expected<std::vector<CompareInput>> ReadCompareInputs(const CompareOptions& options) {
  std::vector<CompareInput> inputs;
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
    inputs.push_back({p, j.value("sequence", p.parent_path().filename().string()), j["estimates"]});
  }
  return inputs;
}

// One filled pivot cell, for the --compare plots.
struct CompareCell {
  std::string method, align, sequence;
  double ate_rmse_m = 0, rotation_rmse_deg = 0;
};

// compare_ate_rmse: rows (method, alignment), columns sequences. A cell that is already filled is
// never overwritten: the second row gets the method label "<method> (<results folder>)".
Expected<io::ResultTable> ComparePivot(const std::vector<CompareInput>& inputs, CompareSummary* summary,
                                       std::vector<CompareCell>* cells) {
  std::vector<std::string> sequences;
  std::vector<std::pair<std::string, std::string>> keys;  // (method, align) in first-seen order
  std::map<std::tuple<std::string, std::string, std::string>, double> ate;
  for (const auto& in : inputs) {
    if (std::find(sequences.begin(), sequences.end(), in.sequence) == sequences.end())
      sequences.push_back(in.sequence);
    for (const auto& e : in.estimates) {
      bool found = false;
      const double v = Get(e, {"ate", "rmse"}, &found);
      std::string m = e.value("name", std::string("?"));
      const std::string align =
          e.contains("alignment") ? e["alignment"].value("method", std::string("")) : std::string("");
      if (found && ate.count({m, align, in.sequence})) {
        const std::string other = m + " (" + FolderNameOf(in.path) + ")";
        const std::string w = in.path.string() + ": a second '" + m + "' row (alignment " + align + ") for sequence '" +
                              in.sequence + "': shown as '" + other + "' in the pivot";
        SEMSLAM_LOG_WARN("{}", w);
        summary->warnings.push_back(w);
        m = other;
      }
      if (std::find(keys.begin(), keys.end(), std::make_pair(m, align)) == keys.end()) keys.emplace_back(m, align);
      if (found) ate[{m, align, in.sequence}] = v;
      bool rot_found = false;
      const double rot = Get(e, {"ate_rotation_deg", "rmse"}, &rot_found);
      if (found) cells->push_back({m, align, in.sequence, v, rot_found ? rot : kCompareNaN});
    }
  }
  std::vector<std::string> cols{"method", "align"};
  cols.insert(cols.end(), sequences.begin(), sequences.end());
  io::ResultTable pivot(cols);
  pivot.title = "ATE RMSE [m]";
  for (const auto& [m, align] : keys) {
    std::vector<io::TableCell> row{m, align};
    for (const auto& s : sequences) {
      auto it = ate.find({m, align, s});
      row.push_back(it == ate.end() ? io::TableCell(std::monostate{}) : io::TableCell(it->second));
    }
    SEMSLAM_RETURN_IF_ERROR(pivot.AddRow(row));
  }
  return pivot;
}

// plots/ of --compare: ATE RMSE and rotation RMSE per sequence as grouped bars, and the ATE RMSE
// of each method over the sequences as a boxplot. A method keeps one colour in every plot (the
// palette by first appearance, as estimate k in eval_ate's plots); with several alignments in the
// inputs a series is "<method> (<alignment>)".
std::map<std::string, std::string> ComparePlots(const std::vector<CompareCell>& cells) {
  std::map<std::string, std::string> plots;
  if (cells.empty()) return plots;
  std::vector<std::string> methods, sequences;
  bool one_align = true;
  for (const auto& c : cells) {
    if (std::find(methods.begin(), methods.end(), c.method) == methods.end()) methods.push_back(c.method);
    if (std::find(sequences.begin(), sequences.end(), c.sequence) == sequences.end()) sequences.push_back(c.sequence);
    one_align = one_align && c.align == cells.front().align;
  }
  std::vector<SvgBar> ate, rot;
  std::vector<std::string> labels;
  std::map<std::string, std::vector<double>> per_label;
  std::map<std::string, std::string> colors;
  for (const auto& c : cells) {
    const std::string label = one_align ? c.method : c.method + " (" + c.align + ")";
    const size_t k = static_cast<size_t>(std::find(methods.begin(), methods.end(), c.method) - methods.begin());
    colors[label] = SvgPaletteColor(k);
    if (std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
    ate.push_back({c.sequence, label, c.ate_rmse_m, colors[label]});
    rot.push_back({c.sequence, label, c.rotation_rmse_deg, colors[label]});
    per_label[label].push_back(c.ate_rmse_m);
  }
  plots["compare_ate_rmse.svg"] = SvgBarChart("ATE RMSE per sequence", "ATE RMSE [m]", ate);
  plots["compare_rotation_rmse.svg"] = SvgBarChart("ATE rotation RMSE per sequence", "rotation RMSE [deg]", rot);
  std::vector<SvgBox> boxes;
  const std::string group = std::to_string(sequences.size()) + (sequences.size() == 1 ? " sequence" : " sequences");
  for (const auto& l : labels) boxes.push_back({group, l, ComputeBoxplotStats(per_label[l]), colors[l]});
  plots["compare_ate_rmse_boxplot.svg"] =
      SvgBoxplotChart("ATE RMSE over the sequences, per method", "ATE RMSE [m]", boxes, "method");
  return plots;
}

}  // namespace

namespace {

// The gate of eval_ate --compare: rows match by method, sequence and alignment; every error metric
// is lower-is-better.
io::ComparisonOptions TrajectoryComparisonOptions(const CompareOptions& options) {
  io::ComparisonOptions c;
  c.out_dir = options.out_dir;
  c.table_formats = options.table_formats;
  c.baseline = options.baseline;
  c.baseline_hint = "the compare_table.json of an earlier eval_ate --compare";
  c.gate.key_columns = {"method", "sequence", "align"};
  for (const char* m : {"ate_rmse_m", "ate_rot_rmse_deg", "rpe_trans_rmse_m", "rpe_rot_rmse_deg", "kitti_t_err_pct",
                        "kitti_r_err_deg_per_100m"})
    c.gate.metrics.push_back({m, io::MetricDirection::kLowerIsBetter});
  c.gate.max_regression_pct = options.max_regression_pct;
  return c;
}

}  // namespace

Expected<CompareSummary> RunCompare(const CompareOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<CompareInput> inputs, ReadCompareInputs(options));
  // One pair of RPE columns per RPE delta/unit: rows of different deltas are never in one column.
  std::vector<std::string> labels;
  for (const auto& in : inputs)
    for (const auto& e : in.estimates)
      if (std::find(labels.begin(), labels.end(), RpeLabel(e)) == labels.end()) labels.push_back(RpeLabel(e));
  io::ResultTable table(TableColumns(labels));
  table.title = "eval_ate --compare";
  for (const auto& in : inputs)
    for (const auto& e : in.estimates) SEMSLAM_RETURN_IF_ERROR(table.AddRow(RowFromJson(e, in.sequence, labels)));
  CompareSummary pivot_notes;
  std::vector<CompareCell> cells;
  SEMSLAM_ASSIGN_OR_RETURN(const io::ResultTable pivot, ComparePivot(inputs, &pivot_notes, &cells));
  SEMSLAM_ASSIGN_OR_RETURN(CompareSummary summary, io::WriteComparison(table, TrajectoryComparisonOptions(options)));
  summary.warnings = pivot_notes.warnings;
  SEMSLAM_RETURN_IF_ERROR(
      WriteTables(pivot, options.out_dir, "compare_ate_rmse", options.table_formats, &summary.written));
  const std::map<std::string, std::string> plots = ComparePlots(cells);
  if (!plots.empty()) {
    const fs::path dir = options.out_dir / "plots";
    SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(dir));
    for (const auto& [name, svg] : plots) {
      SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / name, svg));
      summary.written.push_back(dir / name);
    }
  }
  return summary;
}

}  // namespace semslam::eval
