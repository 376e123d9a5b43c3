// mvs_depth as one call: mvs::RunMvsDepth into a staging folder, then run.json and the summary
// line. docs/tools/mvs_depth.md.
#pragma once

#include "semslam/mvs/mvs_depth.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

Expected<mvs::MvsDepthSummary> RunMvsDepthTool(const mvs::MvsDepthOptions& options, const ToolContext& context);

}  // namespace semslam::pipeline
