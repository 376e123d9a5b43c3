// fuse_tsdf as one call: mapping::RunFuseTsdf, then run.json and the summary line.
// docs/tools/fuse_tsdf.md.
#pragma once

#include "semslam/mapping/fuse_tsdf.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

Expected<mapping::FuseTsdfSummary> RunFuseTsdfTool(const mapping::FuseTsdfOptions& options,
                                                   const ToolContext& context);

}  // namespace semslam::pipeline
