// map_objects as one call: objects::RunMapObjects staged into --out, then run.json and the summary
// line. docs/tools/map_objects.md.
#pragma once

#include "semslam/objects/map_objects.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

Expected<objects::MapObjectsSummary> RunMapObjectsTool(const objects::MapObjectsOptions& options,
                                                      const ToolContext& context);

}  // namespace semslam::pipeline
