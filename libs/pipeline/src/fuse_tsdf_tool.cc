#include "semslam/pipeline/fuse_tsdf_tool.h"

#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/logging.h"

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;

// Fuses into `dir` (the staging folder) and writes run.json there; run.json records `o` as given.
Expected<mapping::FuseTsdfSummary> FuseAndRecord(const mapping::FuseTsdfOptions& o, const fs::path& dir,
                                                 const ToolContext& context) {
  mapping::FuseTsdfOptions staged = o;
  staged.out_dir = dir;
  SEMSLAM_ASSIGN_OR_RETURN(mapping::FuseTsdfSummary s, mapping::RunFuseTsdf(staged));
  for (auto& p : s.outputs) p = Unstaged(p, dir, o.out_dir);
  RunRecord record;
  record.options = o;
  record.inputs = {{"dataset", o.dataset.string()},
                   {"from_map", o.from_map.string()},
                   {"layout", s.layout},
                   {"trajectory", o.trajectory.empty() ? "ground truth" : o.trajectory.string()},
                   {"transform", o.transform.string()},
                   {"labels", o.labels_dir.string()},
                   {"dataset_frames", s.dataset_frames},
                   {"depth_registered_to_color", s.depth_registered_to_color}};
  record.results = s;
  record.timings = StageTimingsToJson(s.timings);
  record.timings["total_s"] = s.total_s;
  record.warnings = s.warnings;
  RecordSkippedFrames(o.skip_bad_frames, s.skipped_frames, &record);
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return s;
}

}  // namespace

Expected<mapping::FuseTsdfSummary> RunFuseTsdfTool(const mapping::FuseTsdfOptions& options,
                                                   const ToolContext& context) {
  mapping::FuseTsdfOptions o = options;
  if (context.quiet && !o.progress) o.progress = SilentProgress();
  SEMSLAM_ASSIGN_OR_RETURN(mapping::FuseTsdfSummary s, RunStaged(o.out_dir, context, [&](const fs::path& dir) {
                             return FuseAndRecord(o, dir, context);
                           }));
  SEMSLAM_LOG_INFO("fuse_tsdf: {} frames fused, mesh {} vertices / {} faces, integration {:.2f} ms/frame -> {}",
                   s.frames_fused, s.mesh_vertices, s.mesh_faces, s.Timing("integrate").median_ms,
                   (options.out_dir / "mesh.ply").string());
  return s;
}

}  // namespace semslam::pipeline
