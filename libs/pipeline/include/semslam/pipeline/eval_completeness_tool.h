// eval_completeness as one call: the observed-space mask from a dataset's depth frames (optional),
// eval::RunEvalCompleteness, run.json and the summary lines. docs/tools/eval_completeness.md.
#pragma once

#include <filesystem>

#include "semslam/eval/reconstruction_eval.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

// Observed space from a dataset's depth frames placed by its ground-truth poses (exact stamps).
struct ObservedDatasetOptions {
  std::filesystem::path dataset;  // empty = none
  int pixel_stride = 4;
  int frame_step = 1;
  double max_depth_m = 0;         // 0 = no limit
};

Expected<eval::EvalCompletenessSummary> RunEvalCompletenessTool(const eval::EvalCompletenessOptions& options,
                                                                const ObservedDatasetOptions& observed,
                                                                const ToolContext& context);

}  // namespace semslam::pipeline
