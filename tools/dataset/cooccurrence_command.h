// `dataset cooccurrence`: learns the object co-occurrence table of the co-occurrence CRF
// (libs/objects cooccurrence_crf.h, map_objects --cooccurrence) from ground-truth object maps
// such as the generator's gt_objects.json. Registered by the `dataset` tool's main when
// libs/objects is built; *run is set to the function that runs it (called after ToolMain::Parse).
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

#include "semslam/tools/tool_common.h"

namespace semslam::tools {

void AddCooccurrenceSubcommand(CLI::App& app, const ToolMain& tool, std::function<int()>* run);

}  // namespace semslam::tools
