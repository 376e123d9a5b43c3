#include "semslam/pipeline/dataset_tool.h"

#include <iostream>

#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/logging.h"
#include "semslam/core/progress.h"
#include "semslam/core/timer.h"

namespace semslam::pipeline {

Status RunDatasetInfoTool(const DatasetInfoOptions& options, const ToolContext& context) {
  datasets::OpenOptions open = options.open;
  open.fail_on_error_diagnostics = false;
  SEMSLAM_ASSIGN_OR_RETURN(auto source, datasets::OpenDataset(options.path, open));
  SEMSLAM_ASSIGN_OR_RETURN(const datasets::DatasetSummary summary, datasets::SummarizeDataset(*source, options.summary));
  if (options.json)
    std::cout << datasets::SummaryToJson(summary) << std::endl;
  else
    std::cout << datasets::SummaryToText(summary);
  if (options.strict && summary.has_errors()) {
    // The error line names the first problem (and so the file), not only the folder.
    size_t errors = 0;
    const datasets::Diagnostic* first = nullptr;
    for (const auto& d : summary.diagnostics) {
      if (d.severity != datasets::Severity::kError) continue;
      if (!first) first = &d;
      ++errors;
    }
    std::string more = errors > 1 ? " (and " + std::to_string(errors - 1) + " more error diagnostics, see above)" : "";
    return InvalidArgument(options.path.string() + ": " + first->message + " [" + first->code + "]" + more);
  }
  return Status::Ok();
}

namespace {

// Converts into `dir` (the staging folder) and writes run.json there; run.json records `o` as given.
Expected<datasets::ConvertSummary> ConvertAndRecord(const datasets::ConvertOptions& o, const std::filesystem::path& dir,
                                                    const ToolContext& context, const Stopwatch& timer) {
  datasets::ConvertOptions staged = o;
  staged.output = dir;
  SEMSLAM_ASSIGN_OR_RETURN(datasets::ConvertSummary result, datasets::ConvertDataset(staged));
  for (const auto& d : result.input_diagnostics)
    if (d.severity != datasets::Severity::kInfo) SEMSLAM_LOG_WARN("{}: {} [{}]", o.input.string(), d.message, d.code);
  if (result.depth_pixels_clipped > 0)
    SEMSLAM_LOG_WARN("{} valid depth pixels beyond 13.107 m (65535 / 5000) were written as 0 (invalid)",
                     result.depth_pixels_clipped);
  RunRecord record;
  record.options = o;
  record.inputs = {{"dataset", o.input.string()}, {"layout", result.input_layout}};
  record.results = result;
  record.timings = {{"total_s", timer.ElapsedSeconds()}};
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return result;
}

// Generates into `dir` (the staging folder) and writes run.json there; run.json records `o` as given.
Expected<synth::SynthSummary> SynthAndRecord(const synth::SynthOptions& o, const std::filesystem::path& dir,
                                             const ToolContext& context) {
  synth::SynthOptions staged = o;
  staged.out_dir = dir;
  SEMSLAM_ASSIGN_OR_RETURN(synth::SynthSummary s, synth::RunSynth(staged));
  s.out_dir = o.out_dir;
  RunRecord record;
  record.options = o;
  SplitResultsAndTimings(nlohmann::json(s), &record);
  record.timings["total_s"] = s.total_s;
  record.timings["render_ms_median"] = s.render_ms_median;
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return s;
}

}  // namespace

Expected<datasets::ConvertSummary> RunConvertTool(const datasets::ConvertOptions& options,
                                                  const ToolContext& context) {
  Stopwatch timer;
  datasets::ConvertOptions o = options;
  if (!o.progress) o.progress = LogProgress(2.0);
  // Staging replaces a previous output set; convert asks for --overwrite before it replaces one.
  SEMSLAM_RETURN_IF_ERROR(datasets::CheckConvertOutput(o));
  SEMSLAM_ASSIGN_OR_RETURN(datasets::ConvertSummary result,
                           RunStaged(o.output, context, [&](const std::filesystem::path& dir) {
                             return ConvertAndRecord(o, dir, context, timer);
                           }));
  SEMSLAM_LOG_INFO("wrote {} frames ({} layout) to {}", result.frames, result.input_layout, o.output.string());
  return result;
}

Expected<synth::SynthSummary> RunSynthTool(const synth::SynthOptions& options, const ToolContext& context) {
  synth::SynthOptions o = options;
  if (!o.progress) o.progress = LogProgress(2.0);
  SEMSLAM_ASSIGN_OR_RETURN(synth::SynthSummary s, RunStaged(o.out_dir, context, [&](const std::filesystem::path& dir) {
                             return SynthAndRecord(o, dir, context);
                           }));
  SEMSLAM_LOG_INFO("dataset synth: {} frames ({} scene, {} trajectory, {} triangles) in {:.1f} s -> {}", s.frames,
                   s.scene, s.trajectory, s.triangles, s.total_s, o.out_dir.string());
  return s;
}

}  // namespace semslam::pipeline
