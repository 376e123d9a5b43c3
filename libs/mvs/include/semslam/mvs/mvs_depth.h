// mvs_depth as a library call: depth (and normal) maps for the keyframes of a posed image sequence
// (any semslam dataset; its ground-truth poses unless a trajectory file is given), written as
// depth/<frame>.pfm (z-depth in metres, 0 = no estimate) and normal/<frame>.pfm (3 channels, unit
// normal in the camera frame, 0 where there is no estimate), plus depth_metrics.{md,csv,json}
// when the dataset has depth, fused.ply (mvs::FuseDepthMaps of the filtered maps: x y z nx ny nz
// red green blue) and, with colmap_layout, COLMAP's dense workspace (images/, sparse/, stereo/;
// mvs::WriteColmapDenseWorkspace). The input is a semslam dataset (`dataset`) or a COLMAP workspace
// (`workspace`, mvs::ReadColmapWorkspace; frames are its images sorted by name, frame names their
// names without extension, and its points3D are the sparse points of view selection and of the
// first keyframe's search domain). docs/tools/mvs_depth.md.
//
// Keyframes (dynamic baseline): the first posed frame, then the next frame whose baseline / depth
// ratio to the last keyframe reaches keyframe_baseline_ratio, the scene depth being the median
// depth of the last keyframe's estimate (first keyframe: sqrt(min_depth_m * max_depth_m)). Each
// keyframe's source views come from all posed frames (mvs::SelectSourceViews, at the previous
// keyframe's back-projected depth or the scene depth's ray grid). The search domain is the global
// [min_depth_m, max_depth_m], or with dynamic_domain a RANSAC plane through the previous keyframe's
// points (mvs::DomainFromPlane). After all keyframes: the photometric cost limit, then geometric
// consistency against the neighbouring keyframes (up to 2 either side; with geom_consistency each
// keyframe's PatchMatch is first rerun with the neighbours' photometric depth as a cost term), then
// fusion (each keyframe against fusion.neighbour_keyframes keyframes either side).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "semslam/core/progress.h"
#include "semslam/core/skipped_frame.h"
#include "semslam/core/status.h"
#include "semslam/core/timer.h"
#include "semslam/mvs/consistency.h"
#include "semslam/mvs/fusion.h"
#include "semslam/mvs/georef.h"
#include "semslam/mvs/patch_match.h"
#include "semslam/mvs/search_domain.h"
#include "semslam/mvs/view_selection.h"

namespace semslam::mvs {

struct MvsDepthOptions {
  std::filesystem::path dataset;     // this or workspace
  std::filesystem::path workspace;   // a COLMAP workspace (sparse/ + images/)
  std::string layout = "auto";
  bool skip_bad_frames = false;      // dataset: leave out frames whose files are bad (datasets::OpenOptions)
  std::filesystem::path trajectory;  // world_from_cam; empty: the dataset's ground truth
  double max_time_diff_s = 0.05;     // pose lookup tolerance (interpolation gap / nearest pose)
  std::filesystem::path out_dir;     // required
  size_t first_frame = 0;
  size_t stride = 1;
  size_t max_frames = 0;
  double min_depth_m = 1.0;          // global search range
  double max_depth_m = 200.0;
  bool dynamic_domain = true;
  double keyframe_baseline_ratio = 0.1;
  int neighbour_keyframes = 2;       // consistency partners either side
  // After every keyframe's photometric PatchMatch: a second, geometric-consistency pass per keyframe
  // (mvs::RunPatchMatchGeometric, COLMAP's geom_consistency; patch_match.geom_*) against the
  // photometric maps of the same neighbouring keyframes; the filter then runs on its maps.
  bool geom_consistency = true;
  ViewSelectionOptions views;
  PatchMatchOptions patch_match;
  ConsistencyOptions filter;
  PlaneRansacOptions plane;
  SearchDomainOptions domain;
  FusionOptions fusion;
  bool fuse = true;                  // fused.ply
  bool colmap_layout = true;         // images/, sparse/, stereo/ for colmap stereo_fusion
  size_t colmap_max_points = 20000;  // fused points written as sparse/points3D.txt (overlap for stereo_fusion)
  bool evaluate = true;              // depth metrics when the dataset has depth
  // Geo-reference (docs/tools/mvs_depth.md "Geo-reference"): with a fix file (mvs::ReadGeoFixes:
  // name,lat,lon,alt per image, e.g. the generator's geodetic.csv) the poses are mapped by the
  // Sim(3) enu_from_world (mvs::AlignToEnu of the camera centres onto the fixes in local ENU at
  // geo_origin, "lat,lon,alt", or the first fix) before view selection, so depth, the depth range
  // options and fused.ply are metric and in ENU; geo.json is written beside fused.ply.
  std::filesystem::path geo;
  std::string geo_origin;
  GeoAlignOptions geo_align;
  ProgressCallback progress;         // optional
  Status Check() const;
};

struct MvsKeyframeSummary {
  std::string frame;                  // frame name (the file stem of depth/<frame>.pfm)
  size_t index = 0;                   // dataset frame index
  std::vector<std::string> sources;   // source frame names, cheapest first
  std::vector<double> source_baseline_ratios;
  std::string domain;                 // "global" or "plane"
  double scene_depth_m = 0;
  double patch_match_ms = 0;          // photometric pass
  double geometric_ms = 0;            // geometric-consistency pass (0 without it)
  size_t estimated_pixels = 0;        // after the cost limit
  size_t consistent_pixels = 0;       // after geometric consistency (written)
};

struct MvsDepthMetricsSummary {
  bool evaluated = false;
  double within_1pct = 0, outlier_rate = 0, rmse_m = 0, mean_abs_m = 0, density = 0, abs_rel = 0, delta_1_25 = 0;
  size_t evaluated_pixels = 0;
};

struct MvsGeoSummary {
  bool georeferenced = false;
  std::string fixes_file;
  GeoPoint origin;
  std::string origin_source;               // "geo_origin" or "first fix '<name>'"
  size_t fixes_read = 0;                   // lines of the fix file
  GeoAlignment alignment;                  // enu_from_world (input world -> ENU), its residuals
  std::vector<std::string> outlier_names;  // fixes RANSAC left out
};

struct MvsDepthSummary {
  std::string layout;
  size_t dataset_frames = 0;
  size_t frames_posed = 0;
  size_t sparse_points = 0;        // COLMAP points3D read
  std::vector<MvsKeyframeSummary> keyframes;
  size_t fused_points = 0;
  MvsDepthMetricsSummary metrics;  // pooled over the keyframes
  std::vector<std::pair<std::string, TimingSummary>> timings;  // "read", "patch_match", "filter", "fuse", "write"
  double total_s = 0;
  std::vector<std::filesystem::path> outputs;
  std::vector<std::string> warnings;
  std::vector<SkippedFrame> skipped_frames;  // skip_bad_frames: the frames left out
  MvsGeoSummary geo;
};

Expected<MvsDepthSummary> RunMvsDepth(const MvsDepthOptions& options);

}  // namespace semslam::mvs
