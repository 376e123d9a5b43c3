// What a tool run knows about how it was started; recorded in run.json.
#pragma once

#include <filesystem>
#include <string>

namespace semslam::pipeline {

class InterruptCleanup;

struct ToolContext {
  std::string tool;                // e.g. "fuse_tsdf"
  std::string command_line;        // argv joined by spaces
  std::filesystem::path config;    // the --config file, empty when none
  bool quiet = false;              // --quiet: no summary lines on stdout
  // Where a run registers what to remove when SIGINT / SIGTERM interrupts it (the tool main's
  // signal thread runs it); null in library use.
  InterruptCleanup* cleanup = nullptr;
};

// semslam's version ("0.1.0").
std::string Version();

}  // namespace semslam::pipeline
