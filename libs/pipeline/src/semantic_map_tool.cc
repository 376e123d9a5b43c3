#include "semslam/pipeline/semantic_map_tool.h"

#include <fmt/format.h>

#include "config_loader.h"
#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/logging.h"

namespace semslam::pipeline {

void to_json(nlohmann::json& j, const SemanticMapOptions& o) {
  j = {{"fuse", o.fuse}, {"segment", o.segment}, {"label_stride", o.label_stride}, {"sequential", o.sequential}};
}

void from_json(const nlohmann::json& j, SemanticMapOptions& o) {
  j.at("fuse").get_to(o.fuse);
  j.at("segment").get_to(o.segment);
  j.at("label_stride").get_to(o.label_stride);
  j.at("sequential").get_to(o.sequential);
}

Status LoadConfig(const std::filesystem::path& file, SemanticMapOptions* options) {
  return LoadConfigInto(file, options);
}

Status SemanticMapOptions::Check() const {
  if (label_stride == 0) return InvalidArgument("--label_stride must be >= 1");
  if (!fuse.labels_dir.empty())
    return InvalidArgument(fmt::format("--labels {}: semantic_map segments in process; to fuse a segment folder "
                                       "run fuse_tsdf --labels",
                                       fuse.labels_dir.string()));
  if (!fuse.from_map.empty()) return InvalidArgument("semantic_map fuses a dataset: --from_map is fuse_tsdf's");
  if (segment.model_config.empty()) return InvalidArgument("semantic_map: --model_config FILE is required");
  return fuse.Check();
}

namespace {

namespace fs = std::filesystem;

// Segments and fuses into `dir` (the staging folder) and writes run.json there.
Expected<SemanticMapSummary> SemanticMapAndRecord(const SemanticMapOptions& o, const fs::path& dir,
                                                  const ToolContext& context) {
  Stopwatch wall;
  const double cpu0 = ProcessCpuSeconds();
  segmentation::SegmentRunOptions seg = o.segment;
  seg.dataset = o.fuse.dataset;
  seg.dataset_layout = o.fuse.layout;
  seg.skip_bad_frames = o.fuse.skip_bad_frames;
  seg.stride = 1;
  seg.keyframes.clear();
  seg.max_frames = 0;
  seg.out = dir;
  SEMSLAM_ASSIGN_OR_RETURN(std::unique_ptr<segmentation::FrameSegmenter> segmenter,
                           segmentation::FrameSegmenter::Create(seg));
  mapping::FuseTsdfOptions fuse = o.fuse;
  fuse.out_dir = dir;
  fuse.label_provider_set = segmenter->label_set();
  fuse.read_imu = segmenter->needs_imu();
  if (o.sequential) fuse.prefetch_frames = 0;
  if (!o.sequential && fuse.prefetch_frames < 1) fuse.prefetch_frames = 1;
  const size_t label_stride = o.label_stride;
  fuse.label_provider = [&segmenter, label_stride](size_t index, const RgbdFrame& frame, LabelImage* labels,
                                                   ConfidenceImage* confidence) -> Status {
    if (index % label_stride != 0) return Status::Ok();  // not a keyframe: geometry only
    return segmenter->Segment(frame, labels, confidence);
  };
  SEMSLAM_ASSIGN_OR_RETURN(mapping::FuseTsdfSummary fs_summary, mapping::RunFuseTsdf(fuse));
  SemanticMapSummary s;
  s.fuse = std::move(fs_summary);
  s.segment = segmenter->Summary();
  for (auto& p : s.fuse.outputs) p = Unstaged(p, dir, o.fuse.out_dir);
  s.wall_s = wall.ElapsedSeconds();
  s.cpu_s = ProcessCpuSeconds() - cpu0;
  s.s_per_frame = s.fuse.frames_fused > 0 ? s.wall_s / s.fuse.frames_fused : 0.0;
  s.s_per_keyframe = s.segment.frames > 0 ? s.wall_s / s.segment.frames : 0.0;

  RunRecord record;
  record.options = o;
  record.inputs = {{"dataset", o.fuse.dataset.string()},
                   {"layout", s.fuse.layout},
                   {"trajectory", o.fuse.trajectory.empty() ? "ground truth" : o.fuse.trajectory.string()},
                   {"model_config", o.segment.model_config.string()},
                   {"dataset_frames", s.fuse.dataset_frames}};
  nlohmann::json fuse_json = s.fuse;
  nlohmann::json segment_json = s.segment;
  segment_json.erase("timings");
  record.results = {{"mode", o.sequential ? "sequential" : "pipelined"},
                    {"frames_fused", s.fuse.frames_fused},
                    {"frames_segmented", s.segment.frames},
                    {"wall_s", s.wall_s},
                    {"cpu_s", s.cpu_s},
                    {"s_per_frame", s.s_per_frame},
                    {"s_per_keyframe", s.s_per_keyframe},
                    {"fuse", fuse_json},
                    {"segment", segment_json}};
  // timings: fusion's stages (read, labels, wait, integrate, mesh, write) and segment's (per
  // segmented frame) under their own keys, then the run's totals.
  record.timings = {{"fuse", StageTimingsToJson(s.fuse.timings)},
                    {"segment", StageTimingsToJson(s.segment.stages, s.segment.timings)},
                    {"total_s", s.wall_s},
                    {"cpu_s", s.cpu_s}};
  record.warnings = s.fuse.warnings;
  record.warnings.insert(record.warnings.end(), s.segment.warnings.begin(), s.segment.warnings.end());
  RecordSkippedFrames(o.fuse.skip_bad_frames, s.fuse.skipped_frames, &record);
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return s;
}

}  // namespace

Expected<SemanticMapSummary> RunSemanticMapTool(const SemanticMapOptions& options, const ToolContext& context) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  SemanticMapOptions o = options;
  if (context.quiet && !o.fuse.progress) o.fuse.progress = SilentProgress();
  SEMSLAM_ASSIGN_OR_RETURN(SemanticMapSummary s, RunStaged(o.fuse.out_dir, context, [&](const fs::path& dir) {
                             return SemanticMapAndRecord(o, dir, context);
                           }));
  SEMSLAM_LOG_INFO("semantic_map ({}): {} frames fused, {} segmented with {}, {:.3f} s per frame ({:.3f} s per "
                   "keyframe, CPU {:.1f} s of {:.1f} s wall) -> {}",
                   o.sequential ? "sequential" : "pipelined", s.fuse.frames_fused, s.segment.frames,
                   s.segment.model_name, s.s_per_frame, s.s_per_keyframe, s.cpu_s, s.wall_s,
                   (o.fuse.out_dir / "mesh.ply").string());
  return s;
}

}  // namespace semslam::pipeline
