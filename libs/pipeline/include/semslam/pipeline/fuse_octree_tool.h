// fuse_octree as one call: mapping::RunFuseOctree into a staged --out, then run.json and the
// summary line. docs/tools/fuse_octree.md. (Target semslam::pipeline_octree: it alone links OctoMap.)
#pragma once

#include <filesystem>
#include <string>

#include "semslam/mapping/fuse_octree.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

// fuse_octree's options codec (as options_codec.h's, defined in this target): a flat JSON object,
// the keys of run.json's "options"; a run.json's "options" is a valid --config.
std::string OptionsToJson(const mapping::FuseOctreeOptions& options);
Status OptionsFromJson(const std::string& json_text, mapping::FuseOctreeOptions* options);
Status LoadConfig(const std::filesystem::path& file, mapping::FuseOctreeOptions* options);

Expected<mapping::FuseOctreeSummary> RunFuseOctreeTool(const mapping::FuseOctreeOptions& options,
                                                       const ToolContext& context);

}  // namespace semslam::pipeline
