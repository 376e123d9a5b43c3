// fuse_octree as one call: mapping::RunFuseOctree into a staged --out, then run.json and the
// summary line. docs/tools/fuse_octree.md. (Target semslam::pipeline_octree: it alone links OctoMap.)
#pragma once

#include "semslam/mapping/fuse_octree.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

Expected<mapping::FuseOctreeSummary> RunFuseOctreeTool(const mapping::FuseOctreeOptions& options,
                                                       const ToolContext& context);

}  // namespace semslam::pipeline
