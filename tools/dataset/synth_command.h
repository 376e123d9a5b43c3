// `dataset synth`: the synthetic-scene generator's subcommand (libs/synth), registered by the
// `dataset` tool's main. *run is set to the function that runs it; main calls it after
// ToolMain::Parse when the subcommand was given, so --quiet and --log_level (applied by Parse)
// hold for every log line, as in the other tools. Loads the --config file into the
// subcommand's options when `tool` is "dataset synth".
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

#include "semslam/core/status.h"
#include "semslam/tools/tool_common.h"

namespace semslam::tools {

Status AddSynthSubcommand(CLI::App& app, const ToolMain& tool, std::function<int()>* run);

}  // namespace semslam::tools
