#include "semslam/pipeline/map_objects_tool.h"

#include "options_json_objects.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/logging.h"

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;

// Maps objects into `dir` (the staging folder) and writes run.json there; run.json records `o` as given.
Expected<objects::MapObjectsSummary> MapObjectsAndRecord(const objects::MapObjectsOptions& o, const fs::path& dir,
                                                         const ToolContext& context) {
  objects::MapObjectsOptions staged = o;
  staged.out_dir = dir;
  SEMSLAM_ASSIGN_OR_RETURN(objects::MapObjectsSummary s, objects::RunMapObjects(staged));
  for (auto& p : s.outputs) p = Unstaged(p, dir, o.out_dir);
  RunRecord record;
  record.options = o;
  record.inputs = {{"dataset", o.dataset.string()},
                   {"layout", s.layout},
                   {"trajectory", o.trajectory.empty() ? "ground truth" : o.trajectory.string()},
                   {"transform", o.transform.string()},
                   {"segmentation", o.segmentation_dir.string()},
                   {"dataset_frames", s.dataset_frames}};
  record.results = s;
  record.timings = StageTimingsToJson(s.timings);
  record.timings["total_s"] = s.total_s;
  record.warnings = s.warnings;
  RecordSkippedFrames(o.skip_bad_frames, s.skipped_frames, &record);
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return s;
}

}  // namespace

Expected<objects::MapObjectsSummary> RunMapObjectsTool(const objects::MapObjectsOptions& options,
                                                      const ToolContext& context) {
  objects::MapObjectsOptions o = options;
  if (context.quiet && !o.progress) o.progress = SilentProgress();
  SEMSLAM_ASSIGN_OR_RETURN(objects::MapObjectsSummary s, RunStaged(o.out_dir, context, [&](const fs::path& dir) {
                             return MapObjectsAndRecord(o, dir, context);
                           }));
  SEMSLAM_LOG_INFO("map_objects: {} frames, {} observations -> {} objects ({} dynamic), {} tracks; association "
                   "{:.2f} ms/frame -> {}",
                   s.frames_used, s.observations, s.objects, s.dynamic_objects, s.tracks, [&] {
                     for (const auto& t : s.timings)
                       if (t.first == "associate") return t.second.median_ms;
                     return 0.0;
                   }(), (options.out_dir / "objects.json").string());
  return s;
}

}  // namespace semslam::pipeline
