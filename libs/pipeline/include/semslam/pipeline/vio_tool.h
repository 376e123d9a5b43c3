// vio_run as one call: vio::RunVio, then run.json and the summary line. docs/tools/vio_run.md.
#pragma once

#include "semslam/pipeline/tool_context.h"
#include "semslam/vio/vio_run.h"

namespace semslam::pipeline {

// options.odometry.seed is set from options.seed; progress is logged every 2 s unless quiet.
Expected<vio::VioSummary> RunVioTool(const vio::VioRunOptions& options, const ToolContext& context);

}  // namespace semslam::pipeline
