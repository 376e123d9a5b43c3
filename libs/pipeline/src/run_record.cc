#include "run_record.h"

#include <chrono>
#include <ctime>

#include "semslam/core/file_util.h"
#include "semslam/core/timer.h"

namespace semslam::pipeline {

std::string Version() { return SEMSLAM_VERSION; }

void SplitResultsAndTimings(nlohmann::json summary, RunRecord* record) {
  for (const char* key : {"timings", "total_s"}) {
    const auto it = summary.find(key);
    if (it == summary.end()) continue;
    if (it->is_object())
      record->timings.update(*it);
    else
      record->timings[key] = *it;
    summary.erase(it);
  }
  record->results.update(summary);
}

void RecordSkippedFrames(bool asked, const std::vector<SkippedFrame>& skipped, RunRecord* record) {
  if (!asked && skipped.empty()) return;
  nlohmann::json frames = nlohmann::json::array();
  for (const SkippedFrame& f : skipped) {
    frames.push_back({{"index", f.index}, {"name", f.name}, {"file", f.file.string()}, {"reason", f.reason}});
    record->warnings.push_back("skipped frame " + std::to_string(f.index) + " ('" + f.name + "'): " + f.reason);
  }
  record->results["skipped_frames"] = {{"count", skipped.size()}, {"frames", frames}};
}

nlohmann::json RunJson(const ToolContext& context, const RunRecord& record) {
  nlohmann::json j;
  j["tool"] = context.tool;
  j["version"] = Version();
  j["command_line"] = context.command_line;
  j["config"] = context.config.string();
  j["completed"] = true;
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char buf[64];
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &utc);
  j["finished_utc"] = buf;
  j["options"] = record.options;
  j["inputs"] = record.inputs;
  j["results"] = record.results;
  j["timings"] = record.timings;
  j["warnings"] = record.warnings;
  j["peak_rss_mb"] = static_cast<double>(PeakRssBytes()) / (1024.0 * 1024.0);
  return j;
}

Status WriteRunJson(const std::filesystem::path& dir, const ToolContext& context, const RunRecord& record) {
  return AtomicWriteString(dir / "run.json", RunJson(context, record).dump(2) + "\n");
}

}  // namespace semslam::pipeline
