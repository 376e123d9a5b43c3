// RunFuseOctree: the fuse_octree pipeline as a library call. Reads the frames exactly as
// fuse_tsdf does (FeedFusionFrames: any dataset layout, ground-truth or --trajectory poses,
// optional segment labels, prefetch), inserts each into a SemanticOctree (semantic_octree.h) and
// writes into out_dir:
//   map.ot        the semantic tree (SemanticOctree::Load reads it back)
//   map_color.ot  an octomap::ColorOcTree (octovis opens it), coloured by class or RGB
//   occupied.ply  occupied leaf centres: x y z, label, confidence, colour (io::ReadPly / eval_completeness)
//   labels.csv    the label set the labels refer to
//   slice.pgm, slice.yaml  (write_slice) the 2D occupancy grid of a height band, as ROS map_server reads it
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "semslam/core/timer.h"
#include "semslam/mapping/fuse_tsdf.h"
#include "semslam/mapping/semantic_octree.h"

namespace semslam::mapping {

struct FuseOctreeOptions {
  // The input side, read as fuse_tsdf reads it: dataset, layout, trajectory (+ transform), labels,
  // label source, skip classes, frames without labels, frame selection, prefetch, depth scale,
  // colour, progress, out_dir. Its TSDF / mesher options are not used.
  FuseTsdfOptions input;
  OctreeOptions octree;  // skip_classes are resolved from input.skip_classes
  // map_color.ot: class colours where a voxel has a label (else RGB), or RGB only.
  bool semantic_colors = true;
  bool ascii_ply = false;
  // Also write slice.pgm + slice.yaml (SemanticOctree::SaveSlice) of the band [slice_z_min_m, slice_z_max_m].
  bool write_slice = false;
  double slice_z_min_m = 0.0, slice_z_max_m = 0.0;

  Status Check() const;
};

struct FuseOctreeSummary {
  FuseTsdfSummary input;  // the input side's counts (frames, labels, warnings)
  size_t rays = 0, free_updates = 0, occupied_updates = 0;
  size_t nodes = 0, leaves = 0, occupied_voxels = 0, labelled_voxels = 0;
  size_t memory_bytes = 0;
  std::vector<std::pair<std::string, TimingSummary>> timings;  // read, wait, integrate, write (ms)
  double total_s = 0.0;
  size_t peak_rss_bytes = 0;
  std::vector<std::filesystem::path> outputs;
};

Expected<FuseOctreeSummary> RunFuseOctree(const FuseOctreeOptions& options);

}  // namespace semslam::mapping
