// eval_ate as a library: read GT + estimates, associate, align, compute every metric, and write
// the report (results.json, result tables, aligned trajectories, SVG plots). Also the
// evo_res-like merge of several results.json files (--compare).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <utility>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/status.h"
#include "semslam/core/trajectory.h"
#include "semslam/eval/alignment.h"
#include "semslam/eval/association.h"
#include "semslam/eval/trajectory_metrics.h"
#include "semslam/io/table_regression.h"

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
  std::optional<RpeOptions> rpe_options;  // the delta and unit, set when the RPE was asked for
  KittiResult kitti;
  std::vector<RelativeErrorAtLength> relative;
  CompletionResult completion;
  // posyaw only: VerticalTiltDeg of the pairs (unset when the Sim(3) fit is undetermined).
  std::optional<double> vertical_tilt_deg;
  std::vector<std::string> warnings;  // one line each (also logged by RunEvalAte)
};

// posyaw warns when the estimate's z axis is tilted by more than this from the GT's.
inline constexpr double kPosYawMaxTiltDeg = 5.0;
// A rotation error after alignment whose median exceeds this while its interquartile range stays
// below max(kRotationOffsetMaxIqrDeg, 10% of the median) is a constant rotation offset between the
// two trajectories' bodies (IMU vs camera), not an estimation error: EvaluateTrajectory warns.
inline constexpr double kRotationOffsetMinMedianDeg = 20.0;
inline constexpr double kRotationOffsetMaxIqrDeg = 2.0;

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
  // The GT span a run's completion is measured over: "runs" (default) the GT between the earliest
  // and the latest paired stamp of all evaluated runs, so runs over a sub-range of the GT are
  // complete when they cover what the runs together cover; "gt" the whole GT (inside
  // --t_start_s/--t_end_s), as for --est.
  std::string completion_span = "runs";
  Status Check() const;
};
struct RunOutcome {
  std::string path;
  std::string name;        // table label (DefaultMethodName, "#k" when several share it)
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
  // The GT span completion was measured over (seconds, absolute stamps; both 0 when no run was
  // evaluated or completion_span is "gt").
  double completion_start_s = 0, completion_end_s = 0;
};
RunsSummary SummarizeRuns(std::vector<RunOutcome> runs, const RunsOptions& options);

// ---------------------------------------------------------------------------------------------
// The whole tool.
struct EvalAteOptions {
  std::filesystem::path gt_path;
  std::string gt_format = "auto";                // auto, tum, euroc, kitti, matrix, pose_per_frame
  std::filesystem::path gt_times;                // KITTI times.txt for the GT
  std::vector<std::filesystem::path> est_paths;  // one row per estimate
  std::vector<std::string> est_names;            // labels (default: DefaultMethodName)
  std::string est_format = "auto";
  std::filesystem::path est_times;  // KITTI times.txt for the estimates
  // Equal stamps on consecutive lines: "last" (default: what TUM's evaluate_ate.py does, its dict
  // keeps the last line of a stamp; each dropped line is reported as a warning naming file:line),
  // "first", or "error" (exit 2, for strict CI use).
  std::string duplicate_stamps = "last";
  std::vector<std::filesystem::path> run_paths;  // --runs
  RunsOptions runs;
  std::string sequence;  // label (default: DefaultSequenceName)
  // Which body the GT of a dataset folder given as --gt describes: "camera" (the colour camera,
  // world_from_cam: what libs/datasets delivers) or "body" (the IMU/body frame, world_from_imu, for
  // estimates of the IMU such as published VIO results; needs the dataset's camera-IMU extrinsic).
  // The tool's gt_loader applies it; results.json records it as gt.frame. Files: camera only
  // (the frame is whatever the file holds).
  std::string gt_frame = "camera";
  TrajectoryEvaluationOptions evaluation;
  std::filesystem::path out_dir;
  std::vector<std::string> table_formats{"md", "csv", "json", "tex"};
  bool write_aligned = true;  // DIR/aligned/<name>.txt (TUM)
  bool write_plots = true;    // DIR/plots/*.svg
  // The top view's plane: "xy", "xz", "yz", or "auto" (the two axes of largest GT extent, e.g.
  // x-z for KITTI, whose y is vertical).
  std::string plot_plane = "auto";
  // Reads the GT when set (e.g. a dataset folder through libs/datasets); else io::ReadTrajectory.
  std::function<Expected<Trajectory>(const std::filesystem::path&)> gt_loader;
  Status Check() const;
};

// What eval_ate reads from the run.json beside an estimate (written by the tool that made it).
struct RunInfo {
  std::string tool;     // "vio_run"
  std::string config;   // its --config file, "" when none
  std::string dataset;  // its inputs.dataset, "" when none
};
// The run.json in the file's folder; nullopt when there is none or it is not a tool's run.json.
std::optional<RunInfo> ReadRunInfo(const std::filesystem::path& file);
// Default method label of an estimate: the run.json's tool (":<config stem>" when it ran with
// --config), except for eval_ate's and `dataset`'s own outputs; else the file stem.
std::string DefaultMethodName(const std::filesystem::path& est_path);
// Default sequence label: options.sequence; a dataset folder's name when --gt is one; the dataset
// folder named by an estimate's (then a run's) run.json; the GT file stem, unless it names a role
// (groundtruth, gt, data, poses, ...): then the folder holding it (above EuRoC's mav0/...).
std::string DefaultSequenceName(const EvalAteOptions& options);

// One trajectory's figures, for eval_ate without --gt (evo_traj's infos and speeds).
struct TrajectoryInfo {
  std::string name;
  std::string path;
  size_t poses = 0;
  double start_s = 0, end_s = 0, duration_s = 0;  // stamps in seconds
  double path_length_m = 0;
  double mean_speed_m_s = 0;  // path length / duration (0 for a single pose)
  double max_speed_m_s = 0;   // the largest step length / step time
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero(), end_position = Eigen::Vector3d::Zero();
};
TrajectoryInfo ComputeTrajectoryInfo(const Trajectory& trajectory);

struct EvalAteSummary {
  std::vector<TrajectoryEvaluation> estimates;
  std::vector<TrajectoryInfo> trajectories;  // without --gt: one per --est (nothing is evaluated)
  std::optional<RunsSummary> runs;
  // One per --runs entry, in order: its evaluation, unset for a run that could not be evaluated.
  std::vector<std::optional<TrajectoryEvaluation>> run_evaluations;
  size_t gt_poses = 0;
  std::vector<std::filesystem::path> written;  // files written under out_dir
  std::string results_json;                    // content of DIR/results.json
  std::vector<std::string> warnings;           // every warning line (logged; run.json "warnings")
};

// Without --gt (gt_path empty, --est only): reads the estimates and writes DIR/trajectories.json,
// DIR/trajectories.{md,csv,tex} and DIR/trajectories_table.json (one TrajectoryInfo row each) and
// MakeTrajectoryOnlyPlots' plots/, like evo_traj. Otherwise it
// evaluates everything in memory first, then writes DIR/results.json, DIR/results.{md,csv,tex}
// and DIR/results_table.json, DIR/alignment.txt (the first estimate's gt_from_est) and
// DIR/alignments/<name>.txt (every estimate's), DIR/aligned.txt (the first estimate aligned) and
// DIR/aligned/<name>.txt, DIR/plots/{top_view,ate_over_time,relative_error_boxplot}.svg. Any input
// problem is reported before the first file is written.
Expected<EvalAteSummary> RunEvalAte(const EvalAteOptions& options);

// ---------------------------------------------------------------------------------------------
// --compare: merges several results.json into one table (methods x sequences x metrics) and a
// pivot of ATE RMSE (rows method + alignment, columns sequences), like evo_res. Rows whose RPE
// delta/unit differ get separate RPE columns (the delta in the header); a second value for one
// (method, alignment, sequence) cell becomes a row of its own, labelled with its results folder.
// Also DIR/plots/compare_ate_rmse.svg, compare_rotation_rmse.svg (bars per sequence, one colour
// per method) and compare_ate_rmse_boxplot.svg (each method over the sequences).
//
// Regression gate (--baseline FILE --max_regression PCT): FILE is the compare_table.json of an earlier
// --compare (committed, e.g. configs/ci_study/baseline_compare_table.json). Rows match by (method,
// sequence, align); ATE / rotation / RPE RMSE and the KITTI errors may grow by at most PCT % of
// their baseline value; a baseline row missing now fails too (io/table_regression.h). The
// comparison is written in full either way, plus DIR/regression.{md,csv,tex} and regression_table.json; the summary
// says whether the gate passed (the tool then exits 4 naming each regression).
struct CompareOptions {
  std::vector<std::filesystem::path> result_paths;  // results.json files (or folders holding one)
  std::filesystem::path out_dir;
  std::vector<std::string> table_formats{"md", "csv", "json", "tex"};
  std::filesystem::path baseline;    // empty: no gate
  double max_regression_pct = 10.0;  // with baseline
  Status Check() const;
};
// The gate's verdict and the summary: the shape every eval tool's --compare returns (io/table_regression.h).
using CompareGate = io::ComparisonGate;
using CompareSummary = io::ComparisonSummary;
Expected<CompareSummary> RunCompare(const CompareOptions& options);

// DIR/alignment.txt: gt_from_est as 4 lines of 4 numbers (row-major, %.17g; the top-left 3x3 is
// scale * R) after '#' comment lines naming the estimate, method, scale and pairs: the format
// of io/transform_io.h (FormatTransformFile), which eval_completeness and fuse_tsdf --transform read.
std::string AlignmentFileText(const TrajectoryEvaluation& e, const std::string& est_path);

// plots/*.svg by file name (empty without estimates): top_view (the plot_plane), top_view_ate
// (the first estimate coloured by its ATE), ate_over_time
// (with mean and median lines, broken at gaps longer than the completion gap), rpe_over_time,
// rotation_error_over_time, xyz_over_time, rpy_over_time and relative_error_boxplot. Estimate k
// has SvgPaletteColor(k) in every plot; the GT is black and dashed.
std::map<std::string, std::string> MakeTrajectoryPlots(const EvalAteOptions& options, const Trajectory& gt,
                                                       const std::vector<TrajectoryEvaluation>& estimates);
// Trajectories without ground truth (eval_ate --est A --est B --out DIR): plots/top_view.svg (the
// plot_plane; "auto" from the first trajectory's extent), xyz_over_time.svg and rpy_over_time.svg,
// trajectory k in SvgPaletteColor(k), each line broken at gaps longer than max(0.5 s, 10 x its
// median stamp step).
std::map<std::string, std::string> MakeTrajectoryOnlyPlots(const std::string& plot_plane,
                                                           const std::vector<std::string>& names,
                                                           const std::vector<Trajectory>& trajectories);
// The top view's two axes (0 = x, 1 = y, 2 = z) for a plot_plane; "auto": the two of largest GT
// extent, in axis order.
std::pair<int, int> TopViewAxes(const std::string& plot_plane, const Trajectory& gt);

// The SVG plots (exposed for tests): a polyline chart and a boxplot chart as SVG text.
struct SvgSeries {
  std::string label;
  std::vector<Eigen::Vector2d> points;
  std::string color;  // "#rrggbb"; empty = palette
  bool dashed = false;
  bool dotted = false;
};
// Polylines break at non-finite points (a gap in the data). The legend column widens so that no
// label is clipped.
std::string SvgLineChart(const std::string& title, const std::string& x_label, const std::string& y_label,
                         const std::vector<SvgSeries>& series, bool equal_axes);
struct SvgBox {
  std::string group;  // x category (e.g. "10%")
  std::string label;  // series (method)
  BoxplotStats stats;
  std::string color = {};  // "#rrggbb"; empty = palette by series index
};
std::string SvgBoxplotChart(const std::string& title, const std::string& y_label, const std::vector<SvgBox>& boxes,
                            const std::string& x_label = "sub-trajectory length");
// A grouped bar chart (eval_ate --compare): one bar per (group, label), groups along x.
struct SvgBar {
  std::string group;  // x category (a sequence)
  std::string label;  // series (a method)
  double value = 0;   // non-finite: no bar
  std::string color = {};  // "#rrggbb"; empty = palette by series index
};
std::string SvgBarChart(const std::string& title, const std::string& y_label, const std::vector<SvgBar>& bars,
                        const std::string& x_label = "sequence");
// The k-th colour of the plots' palette (10 colours, repeating): estimate k's colour in every plot.
std::string SvgPaletteColor(size_t k);
// A path (equal axes) whose segments are coloured by `values` (one per point; blue = lowest,
// red = highest, with a colour bar), over a reference series (the GT, grey unless coloured).
std::string SvgErrorColoredPath(const std::string& title, const std::string& x_label, const std::string& y_label,
                                const SvgSeries& reference, const SvgSeries& path, const std::vector<double>& values,
                                const std::string& value_label);
// Charts (SvgLineChart's output) stacked vertically in one SVG.
std::string SvgStack(const std::vector<std::string>& charts);

}  // namespace semslam::eval
