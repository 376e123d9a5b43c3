// RunFuseTsdf: the fuse_tsdf pipeline as a library call. Opens any supported dataset, takes the
// poses from its ground truth (default) or from a trajectory file matched by stamp, optionally
// reads per-frame labels and confidences from a `segment` output folder, fuses the frames
// (decoding of the next frames overlaps the integration of the current one), meshes the map and
// writes the outputs atomically into out_dir:
//   mesh.ply    triangle mesh, colour by rgb / semantic class / confidence, with vertex normals and
//               (when labels were fused) label, confidence and instance properties. Instances come
//               from a segment folder whose segmentation.json announces instances/ (detection
//               models): each frame's instance (detection index + 1) takes the map-wide id most of
//               its surface voxels carry (at least half of those with an id, and a fifth of its
//               pixels), else a new id 1, 2, ...
//   labels.csv  the label set the labels refer to
//   points.ply  (write_point_cloud) the mesh vertices as a point cloud with the same properties
//   map.tsdf    (save_map) the raw map, reloadable bit-exactly with mapping::LoadMap
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "semslam/core/frame.h"
#include "semslam/core/label_set.h"
#include "semslam/core/progress.h"
#include "semslam/core/skipped_frame.h"
#include "semslam/core/status.h"
#include "semslam/core/timer.h"
#include "semslam/mapping/integrator.h"
#include "semslam/mapping/mesher.h"
#include "semslam/mapping/semantic.h"

namespace semslam::mapping {

// Which per-pixel semantics of a `segment` folder are fused.
enum class LabelSource {
  kAuto,    // topk/ when the folder has it and its ids are the ids of labels.csv, else argmax
  kArgmax,  // labels/ (+ confidence/): one label with its probability per pixel
  kTopk,    // topk/<frame>.ids.png + .probs.png: the K most probable classes as a distribution
};
const char* LabelSourceName(LabelSource source);
Expected<LabelSource> ParseLabelSource(const std::string& name);  // "auto", "argmax", "topk"

struct FuseTsdfOptions {
  std::filesystem::path dataset;  // required, unless from_map is set
  // Re-mesh a saved map (map.tsdf of a run with save_map) with these mesher and output options
  // instead of fusing: no dataset, poses or labels are read; the voxel size and truncation are the
  // map's, and labels.csv beside the map names its classes. Empty = fuse the dataset.
  std::filesystem::path from_map;
  std::string layout = "auto";    // datasets::OpenDataset layout
  // TUM (or any io::ReadTrajectory format) world_from_cam trajectory; empty = the dataset's ground truth.
  std::filesystem::path trajectory;
  // Optional 4x4 transform file (io/transform_io.h: rigid or Sim(3), e.g. eval_ate's
  // alignment.txt, gt_from_est) applied to every pose of `trajectory` before fusing:
  // world_from_cam becomes target_from_world * world_from_cam (a Sim(3) scales the positions;
  // the depth stays metric). Needs `trajectory`.
  std::filesystem::path transform;
  // A frame takes the pose interpolated between the bracketing trajectory poses when they are at
  // most this far apart, or the nearest pose within this tolerance.
  double max_pose_time_diff_s = 0.05;
  // Frames without a pose are an error unless this is set (then they are skipped and counted).
  bool skip_unposed_frames = false;
  // Frames whose colour or depth file is missing, corrupt or of the wrong type or size are left
  // out with a warning naming the file instead of failing (datasets::OpenOptions::skip_bad_frames;
  // the summary's skipped_frames lists them).
  bool skip_bad_frames = false;
  // Segmentation folder (io/segmentation_folder.h, written by `segment`): labels/<frame name>.png
  // (16-bit ids), optional confidence/<frame name>.png, labels.csv. Empty = no semantics.
  std::filesystem::path labels_dir;
  // With labels_dir: fuse the top-k distributions (topk/<frame>.ids.png, .probs.png, written by
  // `segment --topk K`: K planes stacked vertically) or the argmax labels. Top-k ids are the
  // model's class ids, which are labels.csv's ids unless segment ran with --indoor (the folder's
  // segmentation.json manifest says so, or io::SegmentationFolderReader infers it for a folder
  // without one): then auto falls back to argmax with a warning and topk is an error. labels/ is
  // read in both cases (skip_classes applies to the argmax label).
  LabelSource label_source = LabelSource::kAuto;
  // Classes not fused (names or numeric ids of the label set); applied only with labels_dir.
  std::vector<std::string> skip_classes = {"person"};
  // With labels_dir, a selected frame without labels/<frame>.png (e.g. `segment --stride 10`) is
  // "geometry": fused without labels; "skip": not fused; "error": an error naming the file.
  std::string frames_without_labels = "geometry";
  // In-process labels instead of labels_dir (the semantic_map tool segments inline). Called once
  // per selected frame, in order: in the prefetch thread when prefetch_frames > 0, so that
  // labelling frame k+1 overlaps the integration of frame k, else in the integrating thread. It
  // fills *labels (and *confidence, optional) at the depth image's size, or leaves *labels empty
  // for a frame without labels (frames_without_labels applies, as for a folder without its image).
  // Its time is the "labels" timing, not "read". label_provider_set names its ids. Neither is
  // part of run.json's options.
  using LabelProvider = std::function<Status(size_t frame_index, const RgbdFrame& frame, LabelImage* labels,
                                             ConfidenceImage* confidence)>;
  LabelProvider label_provider;
  LabelSet label_provider_set = IndoorLabelSet();
  bool read_imu = false;  // also decode each frame's IMU samples (for a label_provider that uses them)
  std::filesystem::path out_dir;  // required

  double voxel_size_m = 0.02;
  IntegratorOptions integrator;
  SemanticOptions semantic;  // num_classes is taken from the label set when labels are given
  MesherOptions mesher;
  // Overrides the dataset's raw depth units per metre (0 = the dataset's own scale).
  double depth_units_per_metre = 0.0;
  bool use_color = true;

  // Frame selection: frames first_frame, first_frame + stride, ... (at most max_frames, 0 = all),
  // and of those only keyframes that moved at least this far from the last fused frame (0 = all).
  size_t first_frame = 0;
  size_t stride = 1;
  size_t max_frames = 0;
  double keyframe_min_translation_m = 0.0;
  double keyframe_min_rotation_deg = 0.0;

  // Frames decoded ahead of the integration (prefetch thread); 0 decodes in the integrating thread.
  int prefetch_frames = 3;
  bool write_point_cloud = false;
  bool save_map = false;
  bool ascii_ply = false;
  // Label-preserving decimation (mapping/decimate.h) of the written mesh to at most this many
  // faces (0 = the full mesh); the point cloud (write_point_cloud) keeps every vertex.
  size_t simplify_to = 0;
  ProgressCallback progress;  // null = LogProgress()

  Status Check() const;
};

struct FuseTsdfSummary {
  std::string layout;
  size_t dataset_frames = 0;
  size_t frames_selected = 0;
  size_t frames_fused = 0;
  size_t frames_unposed = 0;  // skipped because no pose covered them
  size_t valid_pixels = 0;    // over all fused frames
  size_t skipped_pixels = 0;  // dropped by skip_classes
  size_t frames_without_labels = 0;  // selected frames with no label image (fused as geometry or skipped)
  size_t instances = 0;              // map-wide instances (segment folders with instances/ and a manifest)
  bool depth_registered_to_color = true;
  bool semantic = false;
  std::string label_source;  // "argmax" or "topk" as resolved ("" without labels)
  int topk = 0;              // K of the fused top-k images (0 = argmax)
  size_t num_classes = 0;
  size_t blocks = 0;
  size_t observed_voxels = 0;
  size_t map_bytes = 0;
  size_t mesh_vertices = 0;
  size_t mesh_faces = 0;             // as written (after simplify_to)
  size_t mesh_faces_extracted = 0;   // before simplify_to
  Eigen::Vector3f mesh_min = Eigen::Vector3f::Zero(), mesh_max = Eigen::Vector3f::Zero();
  double truncation_m = 0.0;
  // Per-stage timings in ms: "read" (decode per frame, in the prefetch thread), "labels" (with
  // label_provider: its time per frame, same thread as "read"), "wait" (time the integration
  // waited for a decoded frame), "integrate" (per frame), "mesh", "simplify" (with simplify_to)
  // and "write" (once).
  std::vector<std::pair<std::string, TimingSummary>> timings;
  TimingSummary Timing(const std::string& stage) const {
    for (const auto& t : timings)
      if (t.first == stage) return t.second;
    return {};
  }
  double total_s = 0.0;
  size_t peak_rss_bytes = 0;
  std::vector<std::filesystem::path> outputs;
  std::vector<std::string> warnings;
  std::vector<SkippedFrame> skipped_frames;  // skip_bad_frames: the frames left out
};

Expected<FuseTsdfSummary> RunFuseTsdf(const FuseTsdfOptions& options);

// fuse_tsdf's input side for any map fused from the same frames (fuse_octree): opens the dataset,
// takes the poses (ground truth or trajectory + transform), selects the frames, plans the labels
// (resolves options->semantic.num_classes and options->integrator.skip_classes from the label set)
// and calls fuse(in, frame name) for every frame in order, decoded ahead when prefetch_frames > 0
// (in.labels is null for a frame without a label image). Fills summary's input fields and the
// "read" / "wait" / "integrate" timings; returns the label set. out_dir and the TSDF options are
// not used. `tool` names the progress and messages.
using FusionFrameSink = std::function<Status(const FrameInput& in, const std::string& frame_name)>;
Expected<LabelSet> FeedFusionFrames(FuseTsdfOptions* options, const char* tool, FuseTsdfSummary* summary,
                                    TimingStats* timings, const FusionFrameSink& fuse);

}  // namespace semslam::mapping
