// Regression gate over result tables: a table of a new run against a committed baseline of the
// same columns (eval_ate --compare --baseline, the CI study). Rows are matched by their key
// columns (method, sequence, alignment, ...); each gated metric may get worse by at most
// max_regression_pct of its baseline value (plus abs_tolerance in the metric's unit). A baseline
// row the new table lacks, or a gated value that became empty or non-finite, fails the gate too;
// rows only in the new table and improvements are reported, never a failure.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "semslam/core/status.h"
#include "semslam/io/table.h"

namespace semslam::io {

enum class MetricDirection { kLowerIsBetter, kHigherIsBetter };

struct GatedMetric {
  std::string column_prefix;  // every column starting with it (RPE columns carry their delta: "rpe_trans_rmse_m (1 frames)")
  MetricDirection direction = MetricDirection::kLowerIsBetter;
};

struct RegressionGateOptions {
  std::vector<std::string> key_columns;  // identify a row; all must be columns of both tables
  std::vector<GatedMetric> metrics;      // at least one
  double max_regression_pct = 10.0;      // >= 0
  double abs_tolerance = 0.0;            // >= 0, in the metric's unit (for baselines near zero)
  Status Check() const;
};

struct MetricRegression {
  std::string row;     // "key1=value1, key2=value2"
  std::string metric;  // the column
  double baseline = 0;
  double current = 0;      // NaN when the value is now empty
  double change_pct = 0;   // signed: + is worse
};

struct RegressionReport {
  size_t rows_compared = 0;
  size_t values_compared = 0;
  std::vector<MetricRegression> regressions;
  std::vector<MetricRegression> improvements;  // beyond the same margin, for the log
  std::vector<std::string> missing_rows;       // in the baseline, not in the new table
  std::vector<std::string> new_rows;           // in the new table only
  bool passed() const { return regressions.empty() && missing_rows.empty(); }
  // One line per regression / missing row ("method=x, sequence=y: ate_rmse_m 0.0120 -> 0.0150 (+25.0 %,
  // allowed +10.0 %)"), the failures first.
  std::vector<std::string> FailureLines(double max_regression_pct) const;
  ResultTable ToTable() const;  // row, metric, baseline, current, change_pct, verdict
};

// Errors (bad input): a key or gated column missing from either table, two rows with one key in a table.
Expected<RegressionReport> CompareToBaseline(const ResultTable& current, const ResultTable& baseline,
                                             const RegressionGateOptions& options);

// The --compare of every eval tool (eval_ate, eval_completeness, eval_objects, mvs_depth): the
// table of runs, optionally gated against a committed baseline table, written to out_dir as
// compare.{md,csv,tex} + compare_table.json and, with a gate, regression.{md,csv,tex} +
// regression_table.json. Each tool builds its table and names its key columns and gated metrics;
// everything after that is this one code path.
struct ComparisonGate {
  bool passed = true;
  size_t rows_compared = 0, values_compared = 0;
  std::vector<std::string> failures;  // RegressionReport::FailureLines: one line per regression or missing row
  std::vector<std::string> new_rows;  // rows the baseline does not have (not a failure)
};
struct ComparisonSummary {
  size_t rows = 0;
  std::vector<std::string> warnings;  // one line each (logged; run.json "warnings")
  std::vector<std::filesystem::path> written;
  std::optional<ComparisonGate> gate;  // with a baseline
};
struct ComparisonOptions {
  std::filesystem::path out_dir;
  std::vector<std::string> table_formats{"md", "csv", "json", "tex"};
  std::filesystem::path baseline;  // empty: no gate
  std::string baseline_hint;       // what the baseline should be, for its read error ("the compare_table.json of ...")
  RegressionGateOptions gate;      // key columns, gated metrics, max_regression_pct (with a baseline)
  Status Check() const;            // formats md/csv/json/tex; with a baseline, gate.Check()
};
// Gates `table` against options.baseline (when given; an unreadable baseline, a missing key or gated
// column is an error naming --baseline and the column), then writes the tables into out_dir (created).
// A failed gate is not an error: the summary says so (the tool exits 4).
Expected<ComparisonSummary> WriteComparison(const ResultTable& table, const ComparisonOptions& options);

}  // namespace semslam::io
