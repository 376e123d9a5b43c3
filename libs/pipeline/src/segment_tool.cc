#include "semslam/pipeline/segment_tool.h"

#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/logging.h"

namespace semslam::pipeline {
namespace {

double MedianMs(const segmentation::SegmentRunSummary& s, const std::string& stage) {
  for (size_t i = 0; i < s.stages.size() && i < s.timings.size(); ++i)
    if (s.stages[i] == stage) return s.timings[i].median_ms;
  return 0.0;
}

// Segments into `dir` (the staging folder) and writes run.json there; run.json records `o` as given.
Expected<segmentation::SegmentRunSummary> SegmentAndRecord(const segmentation::SegmentRunOptions& o,
                                                           const std::filesystem::path& dir,
                                                           const ToolContext& context) {
  segmentation::SegmentRunOptions staged = o;
  staged.out = dir;
  SEMSLAM_ASSIGN_OR_RETURN(segmentation::SegmentRunSummary s, segmentation::RunSegment(staged));
  RunRecord record;
  record.options = o;
  record.inputs = {{"images", o.images_dir.string()},
                   {"dataset", o.dataset.string()},
                   {"model_config", o.model_config.string()}};
  record.results = s;
  record.timings = StageTimingsToJson(s.stages, s.timings);
  record.warnings = s.warnings;
  RecordSkippedFrames(o.skip_bad_frames, s.skipped_frames, &record);
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return s;
}

}  // namespace

Expected<segmentation::SegmentRunSummary> RunSegmentTool(const segmentation::SegmentRunOptions& options,
                                                         const ToolContext& context) {
  segmentation::SegmentRunOptions o = options;
  if (context.quiet && !o.progress) o.progress = SilentProgress();
  SEMSLAM_ASSIGN_OR_RETURN(segmentation::SegmentRunSummary s,
                           RunStaged(o.out, context, [&](const std::filesystem::path& dir) {
                             return SegmentAndRecord(o, dir, context);
                           }));
  SEMSLAM_LOG_INFO("segment: {} frames with {}, median {:.1f} ms per frame (inference {:.1f} ms); {}", s.frames,
                   s.model_name, MedianMs(s, "frame_total"), MedianMs(s, "inference"),
                   (o.out / "run.json").string());
  return s;
}

}  // namespace semslam::pipeline
