// eval_completeness: geometric and semantic accuracy of a reconstruction against ground truth, in
// one run. EvaluateReconstruction works on in-memory meshes / clouds; RunEvalCompleteness reads
// the PLY files, evaluates, and writes metrics.json, the tables and the colourised PLYs.
//
// Pipeline: rec transformed into the GT frame (matrix file) and optionally refined by
// point-to-plane ICP -> meshes sampled uniformly by area, clouds voxel-downsampled -> optional
// crops -> distances both ways (point-to-triangle for meshes, nearest neighbour for clouds) ->
// metrics named by source (docs/tools/eval_completeness.md).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/label_set.h"
#include "semslam/core/mesh.h"
#include "semslam/core/progress.h"
#include "semslam/core/status.h"
#include "semslam/eval/reconstruction_align.h"
#include "semslam/eval/reconstruction_metrics.h"
#include "semslam/eval/reconstruction_sampling.h"

namespace semslam::eval {

// How an input is treated: as a surface (mesh: sampled by area, distances to its triangles) or as
// a cloud (vertices voxel-downsampled, nearest-neighbour distances). kAuto: mesh when it has faces.
enum class SurfaceMode { kAuto, kMesh, kCloud };
const char* SurfaceModeName(SurfaceMode mode);
Expected<SurfaceMode> ParseSurfaceMode(const std::string& name);

// Whether semantic metrics are computed: kAuto when both inputs carry labels; kOn requires them.
enum class SemanticMode { kAuto, kOn, kOff };
const char* SemanticModeName(SemanticMode mode);  // "auto", "on", "off"
Expected<SemanticMode> ParseSemanticMode(const std::string& name);

struct ReconstructionEvalOptions {
  SurfaceMode rec_mode = SurfaceMode::kAuto;
  SurfaceMode gt_mode = SurfaceMode::kAuto;
  SurfaceSamplingOptions sampling;  // for inputs used as meshes
  double voxel_size_m = 0.01;       // downsampling of inputs used as clouds (0: off)

  // gt_from_rec applied to the reconstruction first (rigid or Sim(3)); identity by default.
  Eigen::Matrix4d gt_from_rec = Eigen::Matrix4d::Identity();
  // Point-to-plane ICP refinement after the transform when icp.max_correspondence_distance_m > 0
  // and `icp_enabled`.
  bool icp_enabled = false;
  IcpOptions icp;

  // Crop both sample sets to the GT bounding box grown by this margin (< 0: no crop).
  double crop_margin_m = -1;
  // Keep only samples inside these observed voxels (nullopt: no mask).
  std::optional<VoxelMask> observed_mask;

  std::vector<double> thresholds_m = {0.01, 0.02, 0.05, 0.10};
  double tnt_tau_m = 0.05;                                                        // Tanks and Temples
  std::vector<double> eth3d_tolerances_m = {0.01, 0.02, 0.05, 0.10, 0.20, 0.50};  // ETH3D
  double dtu_max_dist_m = 0.02;                                                   // DTU outlier cap (20 mm)
  double atlas_voxel_m = 0.02;                                                    // ScanNet/Atlas convention
  double atlas_threshold_m = 0.05;

  SemanticMode semantic = SemanticMode::kAuto;
  double label_max_dist_m = 0.05;  // label transfer distance (and "reconstructed" for semantics)
  int ignore_label = 0;            // GT label skipped by semantic metrics (< 0: none)
  // GT samples without a label within label_max_dist_m count as errors in IoU / accuracies
  // (otherwise they are reported apart, and only completeness_of_semantics pays for them).
  bool unpredicted_as_errors = false;
  std::optional<LabelMapping> rec_label_map;
  std::optional<LabelMapping> gt_label_map;

  ProgressCallback progress;  // optional

  Status Check() const;
};

struct Eth3dRow {
  double tolerance_m = 0;
  double accuracy = 0;      // share of reconstruction samples within tolerance of GT
  double completeness = 0;  // share of GT samples within tolerance of the reconstruction
  double f1 = 0;
};

struct DtuResult {
  double max_dist_m = 0;
  double accuracy = 0, completeness = 0, overall = 0;  // capped means (metres), overall = mean of both
};

// ScanNet / Atlas RGB-D convention: both sides as point sets voxel-downsampled at voxel_m,
// nearest-neighbour distances, precision / recall / F at threshold_m, plain means.
struct AtlasResult {
  double voxel_m = 0, threshold_m = 0;
  double accuracy = 0, completeness = 0, precision = 0, recall = 0, fscore = 0;
  size_t rec_points = 0, gt_points = 0;
};

struct SemanticResult {
  SemanticMetrics metrics;
  double label_max_dist_m = 0;
  // Share of evaluated GT samples reconstructed within label_max_dist_m AND correctly labelled.
  double completeness_of_semantics = 0;
  size_t rec_unmapped_labels = 0, gt_unmapped_labels = 0;
};

struct ReconstructionEvalResult {
  std::string rec_mode, gt_mode;  // "mesh" / "cloud" as used
  size_t rec_samples = 0, gt_samples = 0;
  Eigen::Matrix4d gt_from_rec = Eigen::Matrix4d::Identity();  // final (after ICP)
  std::optional<IcpResult> icp;

  DistanceStats accuracy, completeness;
  PrecisionRecall tanks_and_temples;
  std::vector<Eth3dRow> eth3d;
  DtuResult dtu;
  AtlasResult atlas;
  std::optional<SemanticResult> semantic;

  double seconds = 0;
};

// Per-sample data, for colourised outputs and tests.
struct ReconstructionEvalSamples {
  PointCloud rec;                     // reconstruction samples in the GT frame
  std::vector<float> rec_to_gt;       // accuracy distances
  PointCloud gt;                      // GT samples
  std::vector<float> gt_to_rec;       // completeness distances
  std::vector<int32_t> gt_predicted;  // transferred labels (semantic runs), kNoPrediction if none
};

// Errors: kInvalidArgument / kFailedPrecondition for unusable inputs (empty, mesh mode without
// faces, missing labels with semantic kOn, nothing left after cropping); kAlgorithmFailed when
// ICP finds no correspondences.
Expected<ReconstructionEvalResult> EvaluateReconstruction(const Mesh& rec, const Mesh& gt,
                                                          const ReconstructionEvalOptions& options,
                                                          ReconstructionEvalSamples* samples = nullptr);

// metrics.json content: {"accuracy": {"mean", "median", "rmse", "max", "count", "fraction_within":
// {"0.01": ..}}, "completeness": {...}, "tanks_and_temples": {...}, "eth3d": [...], "dtu": {...},
// "scannet_atlas": {...}, "semantic": {...} (when computed), "alignment": {...}, ...}.
std::string MetricsToJson(const ReconstructionEvalResult& result, const LabelSet& labels);

struct EvalCompletenessOptions {
  std::filesystem::path rec_path, gt_path, out_dir;
  std::filesystem::path transform_path;  // optional 4x4 gt_from_rec file
  // Optional PLY whose points mark observed voxels (added to eval.observed_mask when that is set).
  std::filesystem::path observed_voxels_path;
  double observed_voxel_size_m = 0.05;
  int observed_dilation = 1;                                    // voxels grown around each marked voxel
  // Optional label maps (io/label_map.h, configs/label_maps/*.yaml): YAML by class name, the source
  // classes named by the labels.csv beside the PLY (fuse_tsdf and dataset synth write one), the
  // targets by the label set below. A CSV "src_id,dst_id" (deprecated) still reads, with a warning.
  std::filesystem::path rec_label_map_path, gt_label_map_path;
  std::filesystem::path label_set_path;                         // optional labels.csv (default: IndoorLabelSet())
  // GT vertices / faces of these classes (names or ids of the label set above, matched against the
  // GT's own labels) are removed before scoring: fuse_tsdf does not fuse them by default either.
  // One info line and metrics.json's "skipped_classes" say how many were removed.
  std::vector<std::string> skip_classes = {"person"};
  std::vector<std::string> table_formats = {"md", "csv"};       // of md, csv, json, tex
  bool write_colored = true;
  double color_max_dist_m = 0.10;  // distance mapped to the end of the colour ramp
  // The tool (pipeline::RunEvalCompletenessTool) also writes out_dir/viewer/, view_scene's page of
  // the reconstruction coloured by its error (RunEvalCompleteness itself ignores it).
  bool write_viewer = false;
  ReconstructionEvalOptions eval;

  Status Check() const;
};

// What --skip_classes removed from the GT (applied when the GT has labels).
struct SkippedClasses {
  std::vector<std::string> classes;  // names as in the label set
  size_t gt_vertices = 0, gt_vertices_removed = 0;
  size_t gt_faces = 0, gt_faces_removed = 0;
};

struct EvalCompletenessSummary {
  ReconstructionEvalResult result;
  std::optional<SkippedClasses> skipped;  // set when skip_classes was applied to a labelled GT
  std::vector<std::string> warnings;
  std::string metrics_json;  // as written to metrics.json
  std::vector<std::filesystem::path> written;
  double read_seconds = 0, eval_seconds = 0, write_seconds = 0;
};

// Reads the inputs (errors name the file), evaluates, writes DIR/metrics.json, DIR/metrics.<fmt>
// tables and (write_colored) DIR/rec_accuracy.ply, DIR/gt_completeness.ply and, for semantic
// runs, DIR/semantic_errors.ply. Every file is written atomically.
Expected<EvalCompletenessSummary> RunEvalCompleteness(const EvalCompletenessOptions& options);

// Colour ramp for distances: 0 -> blue, max/2 -> green, max -> red, beyond -> dark red.
std::array<uint8_t, 3> DistanceColor(double d, double max_d);

}  // namespace semslam::eval
