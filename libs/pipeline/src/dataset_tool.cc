#include "semslam/pipeline/dataset_tool.h"

#include <iostream>

#include "options_json.h"
#include "run_record.h"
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
  if (options.strict && summary.has_errors())
    return InvalidArgument(options.path.string() + " has error diagnostics (see above)");
  return Status::Ok();
}

Expected<datasets::ConvertSummary> RunConvertTool(const datasets::ConvertOptions& options,
                                                  const ToolContext& context) {
  Stopwatch timer;
  datasets::ConvertOptions o = options;
  if (!o.progress) o.progress = LogProgress(2.0);
  SEMSLAM_ASSIGN_OR_RETURN(datasets::ConvertSummary result, datasets::ConvertDataset(o));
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
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(o.output, context, record));
  SEMSLAM_LOG_INFO("wrote {} frames ({} layout) to {}", result.frames, result.input_layout, o.output.string());
  return result;
}

Expected<synth::SynthSummary> RunSynthTool(const synth::SynthOptions& options, const ToolContext& context) {
  synth::SynthOptions o = options;
  if (!o.progress) o.progress = LogProgress(2.0);
  SEMSLAM_ASSIGN_OR_RETURN(synth::SynthSummary s, synth::RunSynth(o));
  RunRecord record;
  record.options = o;
  SplitResultsAndTimings(nlohmann::json(s), &record);
  record.timings["total_s"] = s.total_s;
  record.timings["render_ms_median"] = s.render_ms_median;
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(o.out_dir, context, record));
  SEMSLAM_LOG_INFO("dataset synth: {} frames ({} scene, {} trajectory, {} triangles) in {:.1f} s -> {}", s.frames,
                   s.scene, s.trajectory, s.triangles, s.total_s, o.out_dir.string());
  return s;
}

}  // namespace semslam::pipeline
