// eval_ate: trajectory evaluation (ATE, RPE, KITTI, rpg relative error, completion) that
// reproduces TUM evaluate_ate.py / evo numbers. Thin main: CLI -> options -> pipeline::RunEvalAteTool.
#include <iostream>
#include <sstream>

#include "semslam/pipeline/eval_ate_tool.h"
#include "semslam/tools/tool_common.h"

namespace {

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string f;
  while (std::getline(ss, f, ','))
    if (!f.empty()) out.push_back(f);
  return out;
}

std::string JoinCommas(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ",") + s;
  return out;
}

// Spellings before units were part of every length/time flag (hidden, deprecated).
void AddDeprecatedSpellings(CLI::App& app, semslam::eval::EvalAteOptions& o, std::string& tables) {
  semslam::tools::AddDeprecatedAlias(app, "--max_diff", "--max_time_diff_s", o.evaluation.association.max_diff_s);
  semslam::tools::AddDeprecatedAlias(app, "--offset", "--time_offset_s", o.evaluation.association.offset_s);
  semslam::tools::AddDeprecatedAlias(app, "--max_interpolation_gap", "--max_interpolation_gap_s", o.evaluation.association.max_interpolation_gap_s);
  semslam::tools::AddDeprecatedAlias(app, "--t_start", "--t_start_s", o.evaluation.association.t_start_s);
  semslam::tools::AddDeprecatedAlias(app, "--t_end", "--t_end_s", o.evaluation.association.t_end_s);
  semslam::tools::AddDeprecatedAlias(app, "--align_t_start", "--align_t_start_s", o.evaluation.alignment.align_t_start_s);
  semslam::tools::AddDeprecatedAlias(app, "--align_t_end", "--align_t_end_s", o.evaluation.alignment.align_t_end_s);
  semslam::tools::AddDeprecatedAlias(app, "--completion_max_gap", "--completion_max_gap_s", o.evaluation.completion_max_gap_s);
  semslam::tools::AddDeprecatedAlias(app, "--success_threshold", "--success_threshold_m", o.runs.success_threshold_m);
  semslam::tools::AddDeprecatedAlias(app, "--tables", "--table_formats", tables);
}

// The association, alignment, RPE and relative-error flags (TrajectoryEvaluationOptions), bound to
// `ev` and to the names parsed after the command line.
void AddEvaluationFlags(CLI::App& app, semslam::eval::TrajectoryEvaluationOptions* ev_ptr, std::string* arithmetic_ptr,
                        std::string* align_ptr, std::string* delta_unit_ptr, bool* no_rpe_ptr) {
  auto& ev = *ev_ptr;
  auto& arithmetic = *arithmetic_ptr;
  auto& align = *align_ptr;
  auto& delta_unit = *delta_unit_ptr;
  auto& no_rpe = *no_rpe_ptr;
  app.add_option("--max_time_diff_s", ev.association.max_diff_s, "association: max |t_gt - (t_est + offset)| in s")
      ->capture_default_str();
  app.add_option("--time_offset_s", ev.association.offset_s, "association: seconds added to the estimate's stamps")
      ->capture_default_str();
  app.add_option("--stamp_arithmetic", arithmetic,
                 "tum: stamps as Python floats like associate.py (bit-exact pairs); exact: int64 ns")
      ->capture_default_str();
  app.add_flag("--interpolate_gt", ev.association.interpolate_gt,
               "interpolate the GT at the estimate's stamps instead of matching stamps");
  app.add_option("--max_interpolation_gap_s", ev.association.max_interpolation_gap_s,
                 "interpolation: max gap between bracketing GT poses in s (0 = no limit)")
      ->capture_default_str();
  app.add_option("--t_start_s", ev.association.t_start_s, "evaluate estimates from this many seconds after the GT start");
  app.add_option("--t_end_s", ev.association.t_end_s, "evaluate estimates up to this many seconds after the GT start");
  app.add_option("--align", align, "none, se3, sim3, scale, posyaw (4-DoF, yaw about z), origin")
      ->capture_default_str();
  app.add_option("--n_to_align", ev.alignment.n_to_align, "estimate the alignment on the first N pairs (0 = all)")
      ->capture_default_str();
  app.add_option("--align_t_start_s", ev.alignment.align_t_start_s, "estimate the alignment on pairs from this time (s after start)");
  app.add_option("--align_t_end_s", ev.alignment.align_t_end_s, "estimate the alignment on pairs up to this time (s after start)");
  app.add_option("--delta", ev.rpe.delta, "RPE delta")->capture_default_str();
  app.add_option("--delta_unit", delta_unit, "RPE delta unit: f (frames), m, s, rad")->capture_default_str();
  app.add_flag("--all_pairs", ev.rpe.all_pairs, "RPE over all pairs (default: consecutive segments)");
  app.add_flag("--no_rpe", no_rpe, "skip RPE");
  app.add_option("--rel_percentages", ev.relative.percentages, "rpg relative error: sub-trajectory lengths in % of the path")
      ->capture_default_str();
}

int Main(int argc, char** argv) {
  namespace eval = semslam::eval;
  semslam::tools::ToolMain tool("eval_ate", argc, argv);
  eval::EvalAteOptions o;
  if (semslam::Status s = tool.PreloadConfig(&o); !s.ok()) return tool.Fail(s);
  CLI::App app{
      "eval_ate: ATE / RPE / KITTI / relative-error evaluation of trajectories (TUM evaluate_ate.py "
      "compatible association and alignment)"};
  tool.AddStandardFlags(app);

  auto& ev = o.evaluation;
  std::string gt = o.gt_path.string(), out = o.out_dir.string();
  std::vector<std::string> est, runs;
  for (const auto& p : o.est_paths) est.push_back(p.string());
  for (const auto& p : o.run_paths) runs.push_back(p.string());
  std::string align = eval::AlignmentMethodName(ev.alignment.method);
  std::string arithmetic = eval::StampArithmeticName(ev.association.arithmetic);
  std::string delta_unit = eval::DeltaUnitName(ev.rpe.unit);
  std::string tables = JoinCommas(o.table_formats);
  bool no_plots = false, no_aligned = false, no_rpe = false;

  app.add_option("--gt", gt,
                 "ground truth: trajectory file (TUM, EuRoC CSV, KITTI, ...) or dataset folder; without it, the --est "
                 "files are plotted and summarized (like evo_traj)");
  app.add_option("--est", est, "estimated trajectory file(s); one result row each");
  app.add_option("--names", o.est_names,
                 "labels for the --est files (default: the tool of a run.json beside the file, else the file stem)");
  app.add_option("--runs", runs, "several runs of one method on the sequence: success rate, median, spread");
  semslam::tools::CompareFlags compare;
  semslam::tools::AddCompareFlags(app, &compare, "merge these results.json files (or folders) into one table, then exit");
  app.add_option("--out", out, "output folder")->required(o.out_dir.empty());
  app.add_option("--gt_frame", o.gt_frame,
                 "dataset folder --gt: camera (its colour camera's poses) or body (IMU/body frame, e.g. for VIO results)")
      ->capture_default_str();
  app.add_option("--gt_format", o.gt_format, "auto, tum, euroc, kitti, matrix_lines, pose_per_frame")
      ->capture_default_str();
  app.add_option("--est_format", o.est_format, "format of the estimates")->capture_default_str();
  app.add_option("--gt_times", o.gt_times, "KITTI times.txt of the GT (default: times.txt beside it)");
  app.add_option("--est_times", o.est_times, "KITTI times.txt of the estimates");
  app.add_option("--duplicate_stamps", o.duplicate_stamps,
                 "equal stamps on consecutive lines: error, first, last (last = what evaluate_ate.py does)")
      ->capture_default_str();
  app.add_option("--sequence", o.sequence,
                 "sequence label in tables (default: the GT's dataset folder, from --gt or an estimate's run.json, "
                 "else the GT file stem)");
  AddEvaluationFlags(app, &ev, &arithmetic, &align, &delta_unit, &no_rpe);
  app.add_option("--completion_max_gap_s", ev.completion_max_gap_s,
                 "completion: pairs further apart than this (s) are a gap (0 = auto)")
      ->capture_default_str();
  app.add_option("--success_threshold_m", o.runs.success_threshold_m,
                 "--runs: success when ATE RMSE <= this (m, 0 = any)")
      ->capture_default_str();
  app.add_option("--min_completion", o.runs.min_completion, "--runs: success needs this completion (time fraction)")
      ->capture_default_str();
  app.add_option("--completion_span", o.runs.completion_span,
                 "--runs: completion over the GT span all runs cover (runs) or the whole GT (gt)")
      ->capture_default_str();
  app.add_option("--table_formats", tables, "result table formats (comma separated): md, csv, json, tex")
      ->capture_default_str();
  app.add_flag("--no_plots", no_plots, "do not write SVG plots");
  app.add_option("--plot_plane", o.plot_plane,
                 "top view plane: xy, xz, yz, or auto (the two axes of largest GT extent)")
      ->capture_default_str();
  app.add_flag("--no_aligned", no_aligned, "do not write the aligned estimates");

  AddDeprecatedSpellings(app, o, tables);
  if (const int code = tool.Parse(app); code >= 0) return code;

  const std::vector<std::string> formats = SplitCommas(tables);
  if (semslam::Status s = compare.Check(); !s.ok()) return tool.Fail(s);
  if (!compare.compare.empty()) {
    semslam::eval::CompareOptions c;
    c.result_paths.assign(compare.compare.begin(), compare.compare.end());
    c.out_dir = out;
    c.table_formats = formats;
    c.baseline = compare.baseline;
    c.max_regression_pct = compare.max_regression_pct;
    return semslam::tools::ExitComparison(tool, semslam::pipeline::RunCompareTool(c, tool.context()), c.baseline, c.out_dir);
  }

  auto method = eval::ParseAlignmentMethod(align);
  if (!method.ok()) return tool.Fail(method.status());
  auto arith = eval::ParseStampArithmetic(arithmetic);
  if (!arith.ok()) return tool.Fail(arith.status());
  auto unit = eval::ParseDeltaUnit(delta_unit);
  if (!unit.ok()) return tool.Fail(unit.status());
  o.gt_path = gt;
  o.est_paths.assign(est.begin(), est.end());
  o.run_paths.assign(runs.begin(), runs.end());
  o.out_dir = out;
  o.table_formats = formats;
  if (no_plots) o.write_plots = false;
  if (no_aligned) o.write_aligned = false;
  if (no_rpe) ev.compute_rpe = false;
  ev.association.arithmetic = *arith;
  ev.alignment.method = *method;
  ev.rpe.unit = *unit;
  return tool.Exit(semslam::pipeline::RunEvalAteTool(o, tool.context()));
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("eval_ate", argc, argv, Main); }
