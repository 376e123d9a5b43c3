// eval_objects as one call: eval::RunEvalObjects into a staging folder, run.json and the summary
// lines. docs/tools/eval_objects.md.
#pragma once

#include "semslam/eval/object_eval.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

Expected<eval::EvalObjectsSummary> RunEvalObjectsTool(const eval::EvalObjectsOptions& options,
                                                      const ToolContext& context);

}  // namespace semslam::pipeline
