#include "semslam/pipeline/eval_completeness_tool.h"

#include <iostream>

#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/progress.h"
#include "semslam/core/timer.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/ply.h"
#include "semslam/pipeline/view_scene_tool.h"

namespace semslam::pipeline {
namespace {

// The voxels of the back-projected depth of every frame_step-th frame with a GT pose at its stamp,
// grown by `dilation` (world = the GT frame).
Expected<eval::VoxelMask> MaskFromFrames(const ObservedDatasetOptions& f, double voxel_size_m, int dilation) {
  const std::string name = f.dataset.string();
  SEMSLAM_ASSIGN_OR_RETURN(auto source, datasets::OpenDataset(f.dataset));
  if (!source->has_depth()) return FailedPrecondition(name + ": the dataset has no depth frames");
  const auto& gt = source->ground_truth();
  if (!gt || gt->empty())
    return FailedPrecondition(name + ": the dataset has no ground-truth poses to place its depth frames");
  if (f.pixel_stride < 1 || f.frame_step < 1)
    return InvalidArgument("--observed_pixel_stride and --observed_frame_step must be >= 1");
  eval::VoxelMask mask(voxel_size_m);
  datasets::ReadOptions read;
  read.color = false;
  read.imu = false;
  size_t used = 0;
  for (size_t i = 0; i < source->size(); i += static_cast<size_t>(f.frame_step)) {
    const auto world_from_cam = gt->PoseAt(source->stamp(i), PoseLookup::ExactOnly());
    if (!world_from_cam) continue;
    SEMSLAM_ASSIGN_OR_RETURN(const RgbdFrame frame, source->Read(i, read));
    SEMSLAM_RETURN_IF_ERROR(
        mask.AddDepthImage(source->camera(), frame.depth, *world_from_cam, f.pixel_stride, dilation, f.max_depth_m)
            .WithContext(name + ": frame '" + frame.name + "' (--observed_voxel_size_m)"));
    ++used;
  }
  if (used == 0) return FailedPrecondition(name + ": no depth frame has a ground-truth pose at its stamp");
  return mask;
}

void PrintSummary(const eval::ReconstructionEvalResult& r, const std::filesystem::path& out_dir) {
  std::cout << "accuracy     mean " << r.accuracy.mean << " m  median " << r.accuracy.median << " m  ("
            << r.rec_samples << " rec samples)\n"
            << "completeness mean " << r.completeness.mean << " m  median " << r.completeness.median << " m  ("
            << r.gt_samples << " GT samples)\n"
            << "F-score@" << r.tanks_and_temples.threshold_m << " m " << r.tanks_and_temples.fscore << "\n";
  if (r.semantic)
    std::cout << "mIoU " << r.semantic->metrics.miou << "  completeness of semantics "
              << r.semantic->completeness_of_semantics << "\n";
  std::cout << "wrote " << (out_dir / "metrics.json").string() << std::endl;
}

// dir/viewer/: view_scene's page of the reconstruction (a mesh, or a point cloud as points),
// coloured by error from dir/rec_accuracy.ply when the rec is scored in its own frame (no
// transform) and the coloured samples were written.
Status WriteEvalViewer(const eval::EvalCompletenessOptions& o, const std::filesystem::path& dir,
                       const ToolContext& context) {
  SEMSLAM_ASSIGN_OR_RETURN(const PointCloud rec, io::ReadPly(o.rec_path));
  ViewSceneOptions v;
  (rec.num_faces() > 0 ? v.mesh : v.points) = o.rec_path;
  const std::filesystem::path beside = o.rec_path.parent_path() / "labels.csv";
  if (std::filesystem::exists(beside)) v.labels = beside;
  if (o.transform_path.empty() && o.write_colored && rec.num_faces() > 0) v.eval = dir;
  v.error_max_m = o.color_max_dist_m;
  v.out = dir / "viewer";
  ToolContext quiet = context;
  quiet.quiet = true;
  return RunViewScene(v, quiet).status().WithContext("eval_completeness --viewer");
}

// Evaluates into `dir` (the staging folder) and writes run.json there; run.json records `o` as given.
Expected<eval::EvalCompletenessSummary> EvaluateAndRecord(const eval::EvalCompletenessOptions& o,
                                                          const ObservedDatasetOptions& observed,
                                                          const std::filesystem::path& dir,
                                                          const ToolContext& context, const Stopwatch& total) {
  eval::EvalCompletenessOptions staged = o;
  staged.out_dir = dir;
  SEMSLAM_ASSIGN_OR_RETURN(eval::EvalCompletenessSummary summary, eval::RunEvalCompleteness(staged));
  if (o.write_viewer) {
    SEMSLAM_RETURN_IF_ERROR(WriteEvalViewer(o, dir, context));
    summary.written.push_back(dir / "viewer" / "index.html");
  }
  for (auto& p : summary.written) p = Unstaged(p, dir, o.out_dir);

  RunRecord record;
  record.options = o;
  record.inputs = {{"rec", o.rec_path.string()}, {"gt", o.gt_path.string()}};
  if (!o.transform_path.empty()) record.inputs["transform"] = o.transform_path.string();
  if (!observed.dataset.empty()) {
    record.inputs["observed_dataset"] = {{"dataset", observed.dataset.string()},
                                         {"pixel_stride", observed.pixel_stride},
                                         {"frame_step", observed.frame_step},
                                         {"max_depth_m", observed.max_depth_m}};
  }
  record.results = nlohmann::json::parse(summary.metrics_json);
  record.warnings = summary.warnings;
  record.timings = {{"read_s", summary.read_seconds},
                    {"eval_s", summary.eval_seconds},
                    {"write_s", summary.write_seconds},
                    {"total_s", total.ElapsedSeconds()}};
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return summary;
}

}  // namespace

Expected<eval::EvalCompletenessSummary> RunEvalCompletenessTool(const eval::EvalCompletenessOptions& options,
                                                                const ObservedDatasetOptions& observed,
                                                                const ToolContext& context) {
  Stopwatch total;
  eval::EvalCompletenessOptions o = options;
  if (!context.quiet && !o.eval.progress) o.eval.progress = LogProgress(1.0);
  if (!observed.dataset.empty()) {
    if (!(o.observed_voxel_size_m > 0)) return InvalidArgument("--observed_voxel_size_m must be > 0");
    SEMSLAM_ASSIGN_OR_RETURN(o.eval.observed_mask, MaskFromFrames(observed, o.observed_voxel_size_m,
                                                                  o.observed_dilation));
  }
  SEMSLAM_ASSIGN_OR_RETURN(eval::EvalCompletenessSummary summary,
                           RunStaged(o.out_dir, context, [&](const std::filesystem::path& dir) {
                             return EvaluateAndRecord(o, observed, dir, context, total);
                           }));
  if (!context.quiet) PrintSummary(summary.result, o.out_dir);
  return summary;
}

}  // namespace semslam::pipeline
