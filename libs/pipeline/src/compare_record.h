// The staged run of a --compare (private to libs/pipeline), shared by eval_ate --compare and
// RunCompareRunsTool: the comparison into a staging folder, run.json, the summary lines.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "semslam/io/table_regression.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

struct StagedComparison {
  std::filesystem::path out_dir;
  nlohmann::json options;                    // run.json "options"
  std::vector<std::filesystem::path> inputs;  // run.json inputs.compare
  std::filesystem::path baseline;            // empty: no gate
  double max_regression_pct = 10.0;
  // Writes the comparison into `dir` (the staging folder).
  std::function<Expected<io::ComparisonSummary>(const std::filesystem::path& dir)> compare;
};

Expected<io::ComparisonSummary> RunStagedComparison(const StagedComparison& c, const ToolContext& context);

}  // namespace semslam::pipeline
