#include "semslam/pipeline/mvs_depth_tool.h"

#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/logging.h"

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;

// Runs into `dir` (the staging folder) and writes run.json there; run.json records `o` as given.
Expected<mvs::MvsDepthSummary> MvsDepthAndRecord(const mvs::MvsDepthOptions& o, const fs::path& dir,
                                                 const ToolContext& context) {
  mvs::MvsDepthOptions staged = o;
  staged.out_dir = dir;
  SEMSLAM_ASSIGN_OR_RETURN(mvs::MvsDepthSummary s, mvs::RunMvsDepth(staged));
  for (auto& p : s.outputs) p = Unstaged(p, dir, o.out_dir);
  RunRecord record;
  record.options = o;
  record.inputs = {{o.workspace.empty() ? "dataset" : "workspace",
                    o.workspace.empty() ? o.dataset.string() : o.workspace.string()},
                   {"layout", s.layout},
                   {"trajectory", !o.workspace.empty() ? "the workspace's images"
                                  : o.trajectory.empty()   ? "ground truth"
                                                           : o.trajectory.string()},
                   {"dataset_frames", s.dataset_frames},
                   {"frames_posed", s.frames_posed}};
  record.results = s;
  record.timings = StageTimingsToJson(s.timings);
  record.timings["total_s"] = s.total_s;
  nlohmann::json per_keyframe = nlohmann::json::object();
  for (const mvs::MvsKeyframeSummary& k : s.keyframes) per_keyframe[k.frame] = k.patch_match_ms;
  record.timings["patch_match_ms_per_keyframe"] = per_keyframe;
  record.warnings = s.warnings;
  RecordSkippedFrames(o.skip_bad_frames, s.skipped_frames, &record);
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return s;
}

}  // namespace

Expected<mvs::MvsDepthSummary> RunMvsDepthTool(const mvs::MvsDepthOptions& options, const ToolContext& context) {
  mvs::MvsDepthOptions o = options;
  if (context.quiet && !o.progress) o.progress = SilentProgress();
  SEMSLAM_ASSIGN_OR_RETURN(mvs::MvsDepthSummary s, RunStaged(o.out_dir, context, [&](const fs::path& dir) {
                             return MvsDepthAndRecord(o, dir, context);
                           }));
  const TimingSummary pm = [&] {
    for (const auto& t : s.timings)
      if (t.first == "patch_match") return t.second;
    return TimingSummary{};
  }();
  SEMSLAM_LOG_INFO("mvs_depth: {} keyframes, PatchMatch {:.0f} ms median per keyframe, {} fused points{} -> {}",
                   s.keyframes.size(), pm.median_ms, s.fused_points,
                   s.metrics.evaluated ? fmt::format(", {:.1f} % within 1 %, density {:.1f} %",
                                                     100.0 * s.metrics.within_1pct, 100.0 * s.metrics.density)
                                       : std::string(),
                   options.out_dir.string());
  return s;
}

}  // namespace semslam::pipeline
