// The `dataset` tool's subcommands as calls: info (prints a summary), convert and synth (write a
// dataset folder + run.json). docs/tools/dataset.md.
#pragma once

#include <string>

#include "semslam/datasets/dataset_ops.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/pipeline/tool_context.h"
#include "semslam/synth/synth.h"

namespace semslam::pipeline {

struct DatasetInfoOptions {
  std::filesystem::path path;
  datasets::OpenOptions open;
  datasets::SummaryOptions summary;
  bool json = false;    // one JSON object on stdout instead of text
  bool strict = false;  // error diagnostics make the call fail (kInvalidArgument)
};
Status RunDatasetInfoTool(const DatasetInfoOptions& options, const ToolContext& context);

Expected<datasets::ConvertSummary> RunConvertTool(const datasets::ConvertOptions& options,
                                                  const ToolContext& context);

// Progress is logged every 2 s unless options.progress is set (SilentProgress() for --no_progress).
Expected<synth::SynthSummary> RunSynthTool(const synth::SynthOptions& options, const ToolContext& context);

}  // namespace semslam::pipeline
