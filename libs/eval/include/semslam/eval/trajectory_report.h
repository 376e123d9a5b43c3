// eval_ate as a library: read GT + estimates, associate, align, compute every metric, and write
// the report (results.json, result tables, aligned trajectories, SVG plots). Also the
// evo_res-like merge of several results.json files (--compare).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/status.h"
#include "semslam/core/trajectory.h"
#include "semslam/eval/alignment.h"
#include "semslam/eval/association.h"
#include "semslam/eval/trajectory_metrics.h"

namespace semslam::eval {

// ---------------------------------------------------------------------------------------------
// One estimate evaluated against the GT.
struct TrajectoryEvaluationOptions {
  AssociationOptions association;
  AlignmentOptions alignment;
  bool compute_rpe = true;
  RpeOptions rpe;
  bool compute_kitti = true;
  KittiOptions kitti;
  bool compute_relative = true;
  RelativeErrorOptions relative;
  double completion_max_gap_s = 0;  // 0 = automatic (see ComputeCompletion)
  Status Check() const;
};

struct TrajectoryEvaluation {
  std::string name;  // method label
  PoseMatches matches;
  AlignmentResult alignment;
  std::vector<Rigid3d> est_aligned;  // matches.est mapped by the alignment
  AteResult ate;
  std::optional<RpeResult> rpe;  // unset when no pair reaches the delta
  std::string rpe_note;          // why it is unset
  KittiResult kitti;
  std::vector<RelativeErrorAtLength> relative;
  CompletionResult completion;
};

// Fails (kFailedPrecondition) with an explanation on no matching stamps, too few pairs for the
// alignment, or degenerate geometry.
Expected<TrajectoryEvaluation> EvaluateTrajectory(const Trajectory& gt, const Trajectory& est,
                                                  const TrajectoryEvaluationOptions& options,
                                                  const std::string& gt_name = "ground truth",
                                                  const std::string& est_name = "estimate");

// ---------------------------------------------------------------------------------------------
// Several runs of one method on one sequence.
struct RunsOptions {
  double success_threshold_m = 0;  // ATE RMSE at most this (0 = no threshold)
  double min_completion = 0.9;     // and completion time_fraction at least this
  Status Check() const;
};
struct RunOutcome {
  std::string path;
  bool evaluated = false;  // false: unreadable, no matching stamps, alignment failed
  bool success = false;
  std::string failure;  // why it failed
  double ate_rmse_m = 0;
  double completion = 0;
};
struct RunsSummary {
  std::vector<RunOutcome> runs;
  size_t successes = 0;
  double success_rate = 0;
  // Over evaluated runs' ATE RMSE (failed-to-evaluate runs are excluded, counted in success_rate).
  BoxplotStats ate_rmse_m;
};
RunsSummary SummarizeRuns(std::vector<RunOutcome> runs, const RunsOptions& options);

// ---------------------------------------------------------------------------------------------
// The whole tool.
struct EvalAteOptions {
  std::filesystem::path gt_path;
  std::string gt_format = "auto";                // auto, tum, euroc, kitti, matrix, pose_per_frame
  std::filesystem::path gt_times;                // KITTI times.txt for the GT
  std::vector<std::filesystem::path> est_paths;  // one row per estimate
  std::vector<std::string> est_names;            // labels (default: file stems)
  std::string est_format = "auto";
  std::filesystem::path est_times;  // KITTI times.txt for the estimates
  // Equal stamps on consecutive lines: "last" (default: what TUM's evaluate_ate.py does, its dict
  // keeps the last line of a stamp; each dropped line is reported as a warning naming file:line),
  // "first", or "error" (exit 2, for strict CI use).
  std::string duplicate_stamps = "last";
  std::vector<std::filesystem::path> run_paths;  // --runs
  RunsOptions runs;
  std::string sequence;  // label (default: GT file stem)
  TrajectoryEvaluationOptions evaluation;
  std::filesystem::path out_dir;
  std::vector<std::string> table_formats{"md", "csv", "json", "tex"};
  bool write_aligned = true;  // DIR/aligned/<name>.txt (TUM)
  bool write_plots = true;    // DIR/plots/*.svg
  // Reads the GT when set (e.g. a dataset folder through libs/datasets); else io::ReadTrajectory.
  std::function<Expected<Trajectory>(const std::filesystem::path&)> gt_loader;
  Status Check() const;
};

struct EvalAteSummary {
  std::vector<TrajectoryEvaluation> estimates;
  std::optional<RunsSummary> runs;
  size_t gt_poses = 0;
  std::vector<std::filesystem::path> written;  // files written under out_dir
  std::string results_json;                    // content of DIR/results.json
};

// Evaluates everything in memory first, then writes DIR/results.json, DIR/results.{md,csv,tex}
// and DIR/results_table.json, DIR/aligned/<name>.txt, DIR/plots/{top_view,ate_over_time,
// relative_error_boxplot}.svg. Any input problem is reported before the first file is written.
Expected<EvalAteSummary> RunEvalAte(const EvalAteOptions& options);

// ---------------------------------------------------------------------------------------------
// --compare: merges several results.json into one table (methods x sequences x metrics) and a
// pivot of ATE RMSE (rows methods, columns sequences), like evo_res.
struct CompareOptions {
  std::vector<std::filesystem::path> result_paths;  // results.json files (or folders holding one)
  std::filesystem::path out_dir;
  std::vector<std::string> table_formats{"md", "csv", "json", "tex"};
  Status Check() const;
};
struct CompareSummary {
  size_t rows = 0;
  std::vector<std::filesystem::path> written;
};
Expected<CompareSummary> RunCompare(const CompareOptions& options);

// The SVG plots (exposed for tests): a polyline chart and a boxplot chart as SVG text.
struct SvgSeries {
  std::string label;
  std::vector<Eigen::Vector2d> points;
  std::string color;  // "#rrggbb"; empty = palette
  bool dashed = false;
};
std::string SvgLineChart(const std::string& title, const std::string& x_label, const std::string& y_label,
                         const std::vector<SvgSeries>& series, bool equal_axes);
struct SvgBox {
  std::string group;  // x category (e.g. "10%")
  std::string label;  // series (method)
  BoxplotStats stats;
};
std::string SvgBoxplotChart(const std::string& title, const std::string& y_label, const std::vector<SvgBox>& boxes);

}  // namespace semslam::eval
