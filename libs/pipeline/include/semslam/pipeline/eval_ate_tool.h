// eval_ate as one call: evaluates (or, for --compare, merges) trajectories, writes the result
// files, run.json and the one-line summaries on stdout. docs/tools/eval_ate.md.
#pragma once

#include "semslam/core/status.h"
#include "semslam/eval/trajectory_report.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

// A dataset folder as options.gt_path is read through libs/datasets (its ground truth).
Expected<eval::EvalAteSummary> RunEvalAteTool(eval::EvalAteOptions options, const ToolContext& context);
Expected<eval::CompareSummary> RunCompareTool(const eval::CompareOptions& options, const ToolContext& context);

}  // namespace semslam::pipeline
