// segment as one call: segmentation::RunSegment, then run.json and the summary line.
// docs/tools/segment.md.
#pragma once

#include "semslam/pipeline/tool_context.h"
#include "semslam/segmentation/segment_run.h"

namespace semslam::pipeline {

Expected<segmentation::SegmentRunSummary> RunSegmentTool(const segmentation::SegmentRunOptions& options,
                                                         const ToolContext& context);

}  // namespace semslam::pipeline
