// What a tool run knows about how it was started; recorded in run.json.
#pragma once

#include <filesystem>
#include <string>

namespace semslam::pipeline {

struct ToolContext {
  std::string tool;                // e.g. "fuse_tsdf"
  std::string command_line;        // argv joined by spaces
  std::filesystem::path config;    // the --config file, empty when none
  bool quiet = false;              // --quiet: no summary lines on stdout
};

// semslam's version ("0.1.0").
std::string Version();

}  // namespace semslam::pipeline
