#include "semslam/pipeline/vio_tool.h"

#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/logging.h"
#include "semslam/core/timer.h"

namespace semslam::pipeline {
namespace {

// Runs into `dir` (the staging folder) and writes run.json there; run.json records `o` as given.
Expected<vio::VioSummary> RunAndRecord(const vio::VioRunOptions& o, const std::filesystem::path& dir,
                                       const ToolContext& context, const Stopwatch& watch) {
  vio::VioRunOptions staged = o;
  staged.out_dir = dir;
  SEMSLAM_ASSIGN_OR_RETURN(vio::VioSummary s, vio::RunVio(staged));
  RunRecord record;
  record.options = o;
  record.inputs = {{"dataset", o.dataset.string()},
                   {"config", context.config.string()},
                   {"labels", o.labels_dir.string()}};
  record.results = s;
  record.timings = {{"wall_s", watch.ElapsedSeconds()},
                    {"frontend_median_ms", s.frontend.median_ms},
                    {"tracking_median_ms", s.tracking.median_ms},
                    {"backend_median_ms", s.backend.median_ms},
                    {"total_median_ms", s.total.median_ms}};
  RecordSkippedFrames(o.skip_bad_frames, s.skipped_frames, &record);
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return s;
}

}  // namespace

Expected<vio::VioSummary> RunVioTool(const vio::VioRunOptions& options, const ToolContext& context) {
  vio::VioRunOptions o = options;
  o.odometry.seed = o.seed;
  if (!context.quiet && !o.progress) o.progress = LogProgress(2.0);
  Stopwatch watch;
  SEMSLAM_ASSIGN_OR_RETURN(vio::VioSummary s, RunStaged(o.out_dir, context, [&](const std::filesystem::path& dir) {
                             return RunAndRecord(o, dir, context, watch);
                           }));
  SEMSLAM_LOG_INFO(
      "vio_run: {} frames, {} keyframes, {} tracked, {} lost, {} re-initializations; "
      "median ms/frame front-end {:.2f} tracking {:.2f} back-end(kf) {:.2f}",
      s.frames, s.keyframes, s.tracked_frames, s.lost_frames, s.reinitializations, s.frontend.median_ms,
      s.tracking.median_ms, s.backend.median_ms);
  return s;
}

}  // namespace semslam::pipeline
