// `dataset synth`: the synthetic-scene generator's subcommand (libs/synth), registered by the
// `dataset` tool's main. The callback stores the tool's exit code in *exit_code. Loads the
// --config file into the subcommand's options when `tool` is "dataset synth".
#pragma once

#include <CLI/CLI.hpp>

#include "semslam/core/status.h"
#include "semslam/tools/tool_common.h"

namespace semslam::tools {

Status AddSynthSubcommand(CLI::App& app, const ToolMain& tool, int* exit_code);

}  // namespace semslam::tools
