// --compare RUN_DIR... [--baseline FILE --max_regression PCT] of the eval tools whose runs each hold
// one results table (eval_completeness, eval_objects, mvs_depth): one row per run folder, the
// regression gate of io/table_regression.h (io::WriteComparison, as eval_ate --compare), run.json
// and the summary lines. docs/tools/eval_completeness.md "Comparison and regression gate".
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "semslam/core/status.h"
#include "semslam/io/table_regression.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

// How a tool's run folder becomes one row of its --compare table.
struct RunTableSpec {
  std::string tool;          // "eval_objects": the table title and the messages
  std::string results_file;  // the ResultTable JSON each run folder holds ("objects_metrics.json")
  // A long table (metric_column set): each row is one metric, named in metric_column, its value in
  // value_column (eval_completeness, eval_objects). A wide table (metric_column empty): the row whose
  // row_column is row_value, each other column a metric (mvs_depth: image = all).
  std::string metric_column;
  std::string value_column = "value";
  // Long tables: a metric whose source_column is not empty nor plain_source is named
  // "<metric> (<source>)" (eval_completeness: "fscore@0.05m (Tanks and Temples)" and
  // "fscore@0.05m (ScanNet/Atlas)" are two metrics).
  std::string source_column, plain_source;
  std::string row_column, row_value;
  std::vector<io::GatedMetric> metrics;  // gated: every column starting with a prefix, first match wins
};

// The gated metrics of each tool, with their direction (the one list per tool).
RunTableSpec EvalCompletenessRunTable();  // metrics_table.json: accuracy / completeness / F-scores / mIoU
RunTableSpec EvalObjectsRunTable();       // objects_metrics.json: mAP / mAR, centre / yaw errors, MOTA, IDF1
RunTableSpec MvsDepthRunTable();          // depth_metrics.json, row "all": within 1 %, outliers, RMSE, ...

struct RunCompareOptions {
  // Run folders laid out as .../<method>/<sequence>/ (the workflow's): the folder's name is the
  // row's sequence, its parent's name the method. A path to the results file itself is its folder.
  std::vector<std::filesystem::path> run_dirs;
  std::filesystem::path out_dir;
  std::vector<std::string> table_formats{"md", "csv", "json", "tex"};
  std::filesystem::path baseline;    // empty: no gate; else the compare_table.json of an earlier --compare
  double max_regression_pct = 10.0;  // with baseline
  Status Check() const;
};

// Columns method, sequence, then every metric of the runs in first-seen order (a metric a run
// lacks is an empty cell). Errors name the file: unreadable, not the tool's table (missing
// columns), a metric twice in one table, two runs with one method and sequence.
Expected<io::ResultTable> RunFoldersTable(const RunTableSpec& spec, const std::vector<std::filesystem::path>& run_dirs);

// The whole --compare: RunFoldersTable, io::WriteComparison keyed by (method, sequence), into a
// staging folder of out_dir with run.json; prints "compared N rows" and the gate's verdict.
Expected<io::ComparisonSummary> RunCompareRunsTool(const RunTableSpec& spec, const RunCompareOptions& options,
                                                   const ToolContext& context);

}  // namespace semslam::pipeline
