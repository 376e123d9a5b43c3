#include "semslam/pipeline/compare_runs.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <utility>

#include "compare_record.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/logging.h"
#include "semslam/core/timer.h"

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;
using io::MetricDirection;

constexpr MetricDirection kCompareRunsLower = MetricDirection::kLowerIsBetter;
constexpr MetricDirection kCompareRunsHigher = MetricDirection::kHigherIsBetter;

int CompareRunsColumn(const io::ResultTable& t, const std::string& name) {
  const auto& c = t.columns();
  const auto it = std::find(c.begin(), c.end(), name);
  return it == c.end() ? -1 : static_cast<int>(it - c.begin());
}

std::string CompareRunsCellText(const io::TableCell& c) {
  return std::holds_alternative<std::string>(c) ? std::get<std::string>(c) : std::string();
}

// (metric, value) pairs of one run's results table, in its order.
Expected<std::vector<std::pair<std::string, io::TableCell>>> CompareRunsMetrics(const RunTableSpec& spec,
                                                                              const io::ResultTable& t,
                                                                              const fs::path& file) {
  const std::string what = " (expected the " + spec.results_file + " of a " + spec.tool + " run)";
  std::vector<std::pair<std::string, io::TableCell>> out;
  if (!spec.metric_column.empty()) {
    const int m = CompareRunsColumn(t, spec.metric_column), v = CompareRunsColumn(t, spec.value_column);
    if (m < 0 || v < 0)
      return InvalidArgument(file.string() + ": no '" + spec.metric_column + "' and '" + spec.value_column +
                             "' columns" + what);
    const int src = spec.source_column.empty() ? -1 : CompareRunsColumn(t, spec.source_column);
    for (const auto& row : t.rows()) {
      std::string name = CompareRunsCellText(row[m]);
      const std::string source = src < 0 ? std::string() : CompareRunsCellText(row[src]);
      if (!source.empty() && source != spec.plain_source) name += " (" + source + ")";
      out.emplace_back(std::move(name), row[v]);
    }
  } else {
    const int k = CompareRunsColumn(t, spec.row_column);
    if (k < 0) return InvalidArgument(file.string() + ": no '" + spec.row_column + "' column" + what);
    const auto row = std::find_if(t.rows().begin(), t.rows().end(),
                                  [&](const auto& r) { return CompareRunsCellText(r[k]) == spec.row_value; });
    if (row == t.rows().end())
      return InvalidArgument(file.string() + ": no row with " + spec.row_column + " '" + spec.row_value + "'" + what);
    for (size_t c = 0; c < t.columns().size(); ++c)
      if (static_cast<int>(c) != k) out.emplace_back(t.columns()[c], (*row)[c]);
  }
  std::vector<std::string> seen;
  for (const auto& [name, value] : out) {
    if (name.empty()) return InvalidArgument(file.string() + ": a metric without a name" + what);
    if (std::find(seen.begin(), seen.end(), name) != seen.end())
      return InvalidArgument(file.string() + ": metric '" + name + "' twice (a --compare row holds one value each)");
    seen.push_back(name);
  }
  return out;
}

// The run folder of a --compare argument (a results file stands for its folder), absolute.
fs::path CompareRunsFolder(const RunTableSpec& spec, const fs::path& arg) {
  std::error_code ec;
  fs::path dir = arg;
  if (!fs::is_directory(dir, ec) && dir.filename() == spec.results_file) dir = dir.parent_path();
  const fs::path abs = fs::absolute(dir, ec);
  fs::path norm = (ec ? dir : abs).lexically_normal();
  if (norm.filename().empty()) norm = norm.parent_path();  // a trailing '/'
  return norm;
}

Status CompareRunsWriteRecord(const StagedComparison& c, const fs::path& dir, const ToolContext& context,
                              const io::ComparisonSummary& summary, double seconds) {
  RunRecord record;
  record.options = c.options;
  record.inputs["compare"] = nlohmann::json::array();
  for (const auto& p : c.inputs) record.inputs["compare"].push_back(p.string());
  record.results["rows"] = summary.rows;
  if (summary.gate) {
    const io::ComparisonGate& g = *summary.gate;
    record.inputs["baseline"] = c.baseline.string();
    record.results["gate"] = {{"passed", g.passed},
                              {"max_regression_pct", c.max_regression_pct},
                              {"rows_compared", g.rows_compared},
                              {"values_compared", g.values_compared},
                              {"failures", g.failures},
                              {"new_rows", g.new_rows}};
  }
  record.warnings = summary.warnings;
  record.timings["total_s"] = seconds;
  return WriteRunJson(dir, context, record);
}

}  // namespace

Expected<io::ComparisonSummary> RunStagedComparison(const StagedComparison& c, const ToolContext& context) {
  Stopwatch watch;
  SEMSLAM_ASSIGN_OR_RETURN(io::ComparisonSummary summary,
                           RunStaged(c.out_dir, context, [&](const fs::path& dir) -> Expected<io::ComparisonSummary> {
                             SEMSLAM_ASSIGN_OR_RETURN(io::ComparisonSummary s, c.compare(dir));
                             for (auto& p : s.written) p = Unstaged(p, dir, c.out_dir);
                             SEMSLAM_RETURN_IF_ERROR(CompareRunsWriteRecord(c, dir, context, s, watch.ElapsedSeconds()));
                             return s;
                           }));
  std::cout << "compared " << summary.rows << " rows into " << c.out_dir.string() << "\n";
  if (summary.gate) {
    const io::ComparisonGate& g = *summary.gate;
    std::cout << "regression gate (" << c.baseline.string() << ", max " << c.max_regression_pct
              << " %): " << (g.passed ? "passed" : "FAILED") << ", " << g.values_compared << " values in "
              << g.rows_compared << " rows\n";
    for (const auto& r : g.new_rows) SEMSLAM_LOG_INFO("regression gate: {} is not in the baseline", r);
  }
  return summary;
}

RunTableSpec EvalCompletenessRunTable() {
  RunTableSpec s;
  s.tool = "eval_completeness";
  s.results_file = "metrics_table.json";
  s.metric_column = "metric";
  s.source_column = "source";
  s.plain_source = "semslam";
  // Distances (m) lower is better; fractions, precision / recall / F-scores and the semantic
  // scores higher. Prefixes are exact enough that "accuracy.within_" never meets "accuracy.mean".
  for (const char* m : {"accuracy.mean", "accuracy.median", "accuracy.rmse", "completeness.mean",
                        "completeness.median", "completeness.rmse", "overall [m]", "accuracy [m]", "completeness [m]"})
    s.metrics.push_back({m, kCompareRunsLower});
  for (const char* m : {"accuracy.within_", "completeness.within_", "precision@", "recall@", "fscore@", "accuracy@",
                        "completeness@", "f1@", "mIoU", "overall accuracy", "mean class accuracy"})
    s.metrics.push_back({m, kCompareRunsHigher});
  return s;
}

RunTableSpec EvalObjectsRunTable() {
  RunTableSpec s;
  s.tool = "eval_objects";
  s.results_file = "objects_metrics.json";
  s.metric_column = "metric";
  for (const char* m : {"mAP@", "mAR@", "mota", "idf1"}) s.metrics.push_back({m, kCompareRunsHigher});
  for (const char* m : {"mean_center_error_m@", "mean_yaw_error_deg@", "mean_yaw_error_elongated_deg@"})
    s.metrics.push_back({m, kCompareRunsLower});
  return s;
}

RunTableSpec MvsDepthRunTable() {
  RunTableSpec s;
  s.tool = "mvs_depth";
  s.results_file = "depth_metrics.json";
  s.row_column = "image";
  s.row_value = "all";
  for (const char* m : {"within_1pct_%", "density_%", "delta_1.25_%"}) s.metrics.push_back({m, kCompareRunsHigher});
  for (const char* m : {"outlier_%", "rmse_m", "mean_abs_m", "abs_rel"}) s.metrics.push_back({m, kCompareRunsLower});
  return s;
}

Status RunCompareOptions::Check() const {
  if (run_dirs.empty()) return InvalidArgument("--compare needs at least one run folder");
  if (out_dir.empty()) return InvalidArgument("--out is required");
  if (!std::isfinite(max_regression_pct) || max_regression_pct < 0)
    return InvalidArgument("--max_regression must be a percentage >= 0, got " + std::to_string(max_regression_pct));
  return Status::Ok();
}

Expected<io::ResultTable> RunFoldersTable(const RunTableSpec& spec, const std::vector<fs::path>& run_dirs) {
  std::vector<std::string> metric_names;
  std::vector<std::pair<std::string, std::string>> labels;
  std::vector<std::map<std::string, io::TableCell>> values;
  for (const fs::path& arg : run_dirs) {
    const fs::path dir = CompareRunsFolder(spec, arg);
    const fs::path file = dir / spec.results_file;
    std::error_code ec;
    if (!fs::exists(file, ec))
      return NotFound(file.string() + ": no such file (a " + spec.tool +
                      " --out folder holds it when json is among its table formats)");
    SEMSLAM_ASSIGN_OR_RETURN(const io::ResultTable t, io::ReadResultTableJson(file));
    SEMSLAM_ASSIGN_OR_RETURN(const auto metrics, CompareRunsMetrics(spec, t, file));
    const std::pair<std::string, std::string> label{dir.parent_path().filename().string(), dir.filename().string()};
    if (std::find(labels.begin(), labels.end(), label) != labels.end())
      return InvalidArgument(arg.string() + ": a second run of method '" + label.first + "' on sequence '" +
                             label.second + "' (the row key is the run folder's parent and own name)");
    labels.push_back(label);
    values.emplace_back();
    for (const auto& [name, value] : metrics) {
      if (std::find(metric_names.begin(), metric_names.end(), name) == metric_names.end()) metric_names.push_back(name);
      values.back()[name] = value;
    }
  }
  std::vector<std::string> columns{"method", "sequence"};
  columns.insert(columns.end(), metric_names.begin(), metric_names.end());
  io::ResultTable table(columns);
  table.title = spec.tool + " --compare";
  for (size_t r = 0; r < labels.size(); ++r) {
    std::vector<io::TableCell> row{labels[r].first, labels[r].second};
    for (const auto& m : metric_names) {
      const auto it = values[r].find(m);
      row.push_back(it == values[r].end() ? io::TableCell(std::monostate{}) : it->second);
    }
    SEMSLAM_RETURN_IF_ERROR(table.AddRow(std::move(row)));
  }
  return table;
}

Expected<io::ComparisonSummary> RunCompareRunsTool(const RunTableSpec& spec, const RunCompareOptions& options,
                                                   const ToolContext& context) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  StagedComparison c;
  c.out_dir = options.out_dir;
  c.inputs = options.run_dirs;
  c.baseline = options.baseline;
  c.max_regression_pct = options.max_regression_pct;
  c.options = {{"compare", nlohmann::json::array()},
               {"out_dir", options.out_dir.string()},
               {"table_formats", options.table_formats},
               {"baseline", options.baseline.string()},
               {"max_regression_pct", options.max_regression_pct}};
  for (const auto& p : options.run_dirs) c.options["compare"].push_back(p.string());
  c.compare = [&](const fs::path& dir) -> Expected<io::ComparisonSummary> {
    SEMSLAM_ASSIGN_OR_RETURN(const io::ResultTable table, RunFoldersTable(spec, options.run_dirs));
    io::ComparisonOptions w;
    w.out_dir = dir;
    w.table_formats = options.table_formats;
    w.baseline = options.baseline;
    w.baseline_hint = "the compare_table.json of an earlier " + spec.tool + " --compare";
    w.gate.key_columns = {"method", "sequence"};
    w.gate.metrics = spec.metrics;
    w.gate.max_regression_pct = options.max_regression_pct;
    return io::WriteComparison(table, w);
  };
  return RunStagedComparison(c, context);
}

}  // namespace semslam::pipeline
