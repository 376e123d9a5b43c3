// semantic_map as one call: fuse_tsdf with segment run in process (segmentation::FrameSegmenter
// as the fusion's mapping::FuseTsdfOptions::label_provider), then run.json and the summary line.
// docs/tools/semantic_map.md.
//
// Pipelined (default): the fusion's prefetch thread decodes and segments frame k+1 while the
// integrating thread fuses frame k (the bounded frame queue of RunFuseTsdf, prefetch_frames
// deep); sequential: decode, segment and integrate each frame in turn in one thread. Both fuse the
// same labels in the same order, so they write the same mesh, and the same mesh as
// `segment` (its --stride label_stride frames) then `fuse_tsdf --labels` on the same frames.
#pragma once

#include <cstddef>
#include <filesystem>

#include "semslam/mapping/fuse_tsdf.h"
#include "semslam/pipeline/tool_context.h"
#include "semslam/segmentation/segment_run.h"

namespace semslam::pipeline {

struct SemanticMapOptions {
  // Dataset, poses, frame selection, TSDF, mesher and out_dir as fuse_tsdf's (labels_dir must be
  // empty; label_provider is set by the run).
  mapping::FuseTsdfOptions fuse;
  // The model and its labelling as segment's: model_config, models_root, indoor, gravity,
  // confidence, temporal_refinement, backend.threads (OpenCV's, process-wide), structure, merge.
  // Its dataset, out, stride, keyframes, max_frames, topk and overlay are not used.
  segmentation::SegmentRunOptions segment;
  // Keyframes: only frames whose dataset index is a multiple of label_stride are segmented (the
  // frames `segment --stride label_stride` segments); the others are fused as geometry.
  size_t label_stride = 1;
  // Segment in the integrating thread (no overlap) instead of the prefetch thread.
  bool sequential = false;

  Status Check() const;
};

struct SemanticMapSummary {
  mapping::FuseTsdfSummary fuse;
  segmentation::SegmentRunSummary segment;  // frames = frames segmented; timings per segmented frame
  double wall_s = 0.0;   // the whole run: open, segment + fuse every frame, mesh, write
  double cpu_s = 0.0;    // process CPU time (user + system, all threads) over the same span
  double s_per_frame = 0.0;     // wall_s / frames fused
  double s_per_keyframe = 0.0;  // wall_s / frames segmented
};

Expected<SemanticMapSummary> RunSemanticMapTool(const SemanticMapOptions& options, const ToolContext& context);

// semantic_map's --config: the keys of its run.json "options" ({"fuse": {...fuse_tsdf's}, "segment":
// {...segment's}, "label_stride", "sequential"}); a run.json's "options" is a valid --config.
Status LoadConfig(const std::filesystem::path& file, SemanticMapOptions* options);

}  // namespace semslam::pipeline
