// The one run.json writer (private to libs/pipeline). Every tool writes run.json beside its
// outputs with the same top-level fields:
//   tool, version, command_line, config, completed, finished_utc, options, inputs, results,
//   timings, warnings, peak_rss_mb
// "options" is the JSON of the tool's resolved Options struct (a valid --config for a re-run);
// "completed" is true: run.json is written last, after every output is in place.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "semslam/core/skipped_frame.h"
#include "semslam/core/status.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

struct RunRecord {
  nlohmann::json options = nlohmann::json::object();
  nlohmann::json inputs = nlohmann::json::object();
  nlohmann::json results = nlohmann::json::object();
  nlohmann::json timings = nlohmann::json::object();
  std::vector<std::string> warnings;
};

// Puts a Summary's JSON into record->results, except its "timings" (and "total_s"), which go to
// record->timings.
void SplitResultsAndTimings(nlohmann::json summary, RunRecord* record);

// run.json's results.skipped_frames of a run with --skip_bad_frames (`asked`) or that left frames
// out: {"count": N, "frames": [{"index", "name", "file", "reason"}, ...]} (index: the frame's
// position among all the dataset's frames), and one warning per frame. Nothing when neither.
void RecordSkippedFrames(bool asked, const std::vector<SkippedFrame>& skipped, RunRecord* record);

// The run.json document for `record` (finished now, peak memory of this process so far).
nlohmann::json RunJson(const ToolContext& context, const RunRecord& record);
// Writes dir/run.json atomically.
Status WriteRunJson(const std::filesystem::path& dir, const ToolContext& context, const RunRecord& record);

}  // namespace semslam::pipeline
