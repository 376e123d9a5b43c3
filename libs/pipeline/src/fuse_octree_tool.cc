#include "semslam/pipeline/fuse_octree_tool.h"

#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/logging.h"

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;

Expected<mapping::FuseOctreeSummary> FuseOctreeAndRecord(const mapping::FuseOctreeOptions& o, const fs::path& dir,
                                                         const ToolContext& context) {
  mapping::FuseOctreeOptions staged = o;
  staged.input.out_dir = dir;
  SEMSLAM_ASSIGN_OR_RETURN(mapping::FuseOctreeSummary s, mapping::RunFuseOctree(staged));
  for (auto& p : s.outputs) p = Unstaged(p, dir, o.input.out_dir);
  RunRecord record;
  record.options = nlohmann::json::parse(OptionsToJson(o));
  record.inputs = {{"dataset", o.input.dataset.string()},
                   {"layout", s.input.layout},
                   {"trajectory", o.input.trajectory.empty() ? "ground truth" : o.input.trajectory.string()},
                   {"labels", o.input.labels_dir.string()},
                   {"dataset_frames", s.input.dataset_frames},
                   {"depth_registered_to_color", s.input.depth_registered_to_color}};
  std::vector<std::string> outputs;
  for (const auto& p : s.outputs) outputs.push_back(p.string());
  record.results = {{"frames_selected", s.input.frames_selected},
                    {"frames_fused", s.input.frames_fused},
                    {"frames_unposed", s.input.frames_unposed},
                    {"frames_without_labels", s.input.frames_without_labels},
                    {"semantic", s.input.semantic},
                    {"label_source", s.input.label_source},
                    {"num_classes", s.input.num_classes},
                    {"valid_pixels", s.input.valid_pixels},
                    {"rays", s.rays},
                    {"free_updates", s.free_updates},
                    {"occupied_updates", s.occupied_updates},
                    {"nodes", s.nodes},
                    {"leaves", s.leaves},
                    {"occupied_voxels", s.occupied_voxels},
                    {"labelled_voxels", s.labelled_voxels},
                    {"memory_bytes", s.memory_bytes},
                    {"outputs", outputs}};
  record.timings = StageTimingsToJson(s.timings);
  record.timings["total_s"] = s.total_s;
  record.warnings = s.input.warnings;
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return s;
}

}  // namespace

Expected<mapping::FuseOctreeSummary> RunFuseOctreeTool(const mapping::FuseOctreeOptions& options,
                                                       const ToolContext& context) {
  mapping::FuseOctreeOptions o = options;
  if (context.quiet && !o.input.progress) o.input.progress = SilentProgress();
  SEMSLAM_ASSIGN_OR_RETURN(mapping::FuseOctreeSummary s, RunStaged(o.input.out_dir, context, [&](const fs::path& dir) {
                             return FuseOctreeAndRecord(o, dir, context);
                           }));
  SEMSLAM_LOG_INFO("fuse_octree: {} frames fused, {} occupied voxels ({} labelled), {} nodes, insertion {:.2f} ms/frame "
                   "-> {}",
                   s.input.frames_fused, s.occupied_voxels, s.labelled_voxels, s.nodes,
                   [&] {
                     for (const auto& t : s.timings)
                       if (t.first == "integrate") return t.second.median_ms;
                     return 0.0;
                   }(),
                   (options.input.out_dir / "map.ot").string());
  return s;
}

}  // namespace semslam::pipeline
