// fuse_octree as one call: mapping::RunFuseOctree into a staged --out, then run.json and the
// summary line. docs/tools/fuse_octree.md. (Target semslam::pipeline_octree: it alone links OctoMap.)
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "semslam/mapping/fuse_octree.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

// fuse_octree's options codec (as options_codec.h's, defined in this target): a flat JSON object,
// the keys of run.json's "options"; a run.json's "options" is a valid --config.
std::string OptionsToJson(const mapping::FuseOctreeOptions& options);
Status OptionsFromJson(const std::string& json_text, mapping::FuseOctreeOptions* options);
Status LoadConfig(const std::filesystem::path& file, mapping::FuseOctreeOptions* options);

// fuse_octree --map: queries on a written map (SemanticOctree's query API), one per line of
// `queries` and of `query_file` ('#' comments), in the map's world frame, metres:
//   point X Y Z                         state (unknown / free / occupied), label, class, probability
//   ray OX OY OZ DX DY DZ [MAX_RANGE_M]  the first occupied cell along the ray (unknown cells passed)
//   box X0 Y0 Z0 X1 Y1 Z1                unknown / free / occupied finest cells in the box
// Each answer is printed as one JSON object per line (stdout); with out_file also written as one
// JSON array (atomic). map: map.ot or the folder holding it (with its labels.csv, which names the
// classes). Errors (exit 2): an unreadable map, a malformed query (naming it and its line).
struct OctreeQueryOptions {
  std::filesystem::path map;
  std::vector<std::string> queries;
  std::filesystem::path query_file;
  std::filesystem::path out_file;
};
Status RunOctreeQueries(const OctreeQueryOptions& options);

Expected<mapping::FuseOctreeSummary> RunFuseOctreeTool(const mapping::FuseOctreeOptions& options,
                                                       const ToolContext& context);

}  // namespace semslam::pipeline
