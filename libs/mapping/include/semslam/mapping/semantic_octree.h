// SemanticOctree: an occupancy octree on liboctomap (semslam::occupancy; OctoMap's headers stay in
// the .cc) whose leaves carry log-odds occupancy with OctoMap's sensor model and clamping, a colour
// and the bounded top-k Bayesian label distribution of fuse_tsdf's semantic layer (semantic.h's
// FuseLabel on the same SemanticVoxel). One depth scan is inserted as OctoMap's insertPointCloud
// does it: depth -> points with fuse_tsdf's depth filter (FilterDepth), the cells on the ray from
// the sensor to each point are free, the point's cell is occupied; each cell is updated once per
// scan, occupied winning; points beyond max_range_m clear their ray up to max_range_m only.
//   kCompatible: every ray is OctoMap's own key ray (computeRayKeys), so the occupancy of every
//                known cell equals liboctomap's insertPointCloud on the same points.
//   kFast:       one ray per distinct endpoint cell, to the cell's centre (OctoMap's "discretize"),
//                traversed by an integer 3D DDA over octree keys; rays in parallel (TBB), cells
//                deduplicated in a bitmap over the scan's key box. Results are deterministic
//                (independent of the thread count).
// Free cells are updated in parallel, one task per octant of the root (the same tree as sequential
// updateNode calls); inner nodes are updated lazily once per scan (updateInnerOccupancy), pruned
// by Prune().
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/label_set.h"
#include "semslam/core/status.h"
#include "semslam/mapping/integrator.h"
#include "semslam/mapping/semantic.h"

namespace semslam::mapping {

enum class OctreeInsertMode { kCompatible, kFast };
const char* OctreeInsertModeName(OctreeInsertMode mode);
Expected<OctreeInsertMode> ParseOctreeInsertMode(const std::string& name);  // "compatible", "fast"

struct OctreeOptions {
  double resolution_m = 0.05;
  // fuse_tsdf's depth filter: depths outside [min_depth_m, max_depth_m] are no measurement.
  double min_depth_m = 0.1;
  double max_depth_m = 5.0;
  // OctoMap's maxrange: a point farther than this from the sensor clears its ray up to this
  // distance and marks nothing occupied. <= 0: no limit.
  double max_range_m = -1.0;
  // Sensor model (OctoMap's defaults).
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamping_min = 0.1192;
  double clamping_max = 0.971;
  double occupancy_threshold = 0.5;
  OctreeInsertMode mode = OctreeInsertMode::kFast;
  // Pixels of these classes are no measurement (needs a label image).
  std::vector<uint16_t> skip_classes;
  int num_threads = 0;  // TBB workers for kFast's rays; 0 = all hardware threads

  Status Check() const;
};

enum class OctreeCellState { kUnknown, kFree, kOccupied };

struct OctreeInsertStats {
  size_t points = 0;          // valid depth pixels
  size_t rays = 0;            // rays traversed
  size_t free_updates = 0;    // cells updated free (once each)
  size_t occupied_updates = 0;
};

// An occupied (or any) leaf: centre, edge length, occupancy probability and attributes.
struct OctreeVoxel {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double size = 0.0;
  float probability = 0.0f;
  std::array<uint8_t, 3> color{0, 0, 0};
  uint16_t label = 0;       // most likely class (0 without label measurements)
  float confidence = 0.0f;  // its posterior probability
};

// A finest-level cell key (OctoMap's OcTreeKey: 16 bits per axis, 32768 = the origin's cell).
struct OctreeCellKey {
  uint16_t x = 0, y = 0, z = 0;
};

class SemanticOctree {
 public:
  // options must pass Check() (SEMSLAM_CHECK).
  SemanticOctree(const OctreeOptions& options, const SemanticOptions& semantic);
  ~SemanticOctree();
  SemanticOctree(SemanticOctree&&) noexcept;
  SemanticOctree& operator=(SemanticOctree&&) noexcept;

  const OctreeOptions& options() const { return options_; }

  // The filtered depth of a frame as world points (float, as OctoMap's point3d) with the pixel
  // index of each, and the sensor origin. Fails on a camera / image size mismatch.
  struct ScanPoints {
    std::vector<Eigen::Vector3f> points;
    std::vector<uint32_t> pixels;
    Eigen::Vector3f origin = Eigen::Vector3f::Zero();
    size_t skipped = 0;  // pixels dropped by skip_classes
  };
  Expected<ScanPoints> PointsOf(const FrameInput& in) const;

  // Inserts one frame: occupancy from depth, colour (in.color) and labels (in.labels with
  // in.confidence, or in.distributions) fused into the occupied cells.
  Expected<OctreeInsertStats> Insert(const FrameInput& in);
  // Inserts world points seen from origin (occupancy only, no attributes).
  OctreeInsertStats InsertPoints(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& origin);

  // Collapses nodes whose eight children are equal leaves (OctoMap's prune).
  void Prune();

  OctreeCellState StateAt(const Eigen::Vector3d& p) const;
  // The most likely label (0 = none) and its posterior at p; label 0 for an unknown or unlabelled cell.
  LabelPosterior LabelAt(const Eigen::Vector3d& p) const;
  // Casts a ray from origin along direction (any length > 0) through known free cells to the first
  // occupied cell within max_range_m (<= 0: no limit; unknown cells are passed). True and the hit
  // cell's centre in *hit when one was found.
  bool CastRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range_m,
               Eigen::Vector3d* hit) const;
  // Finest-level cells in the axis-aligned box [lo, hi] (cells whose centre lies inside) by state.
  struct CellCounts {
    size_t unknown = 0, free = 0, occupied = 0;
  };
  CellCounts CountCells(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const;
  // Every known finest-level cell (pruned leaves expanded), in no particular order.
  void ForEachKnownCell(const std::function<void(const OctreeCellKey&, OctreeCellState)>& fn) const;
  // Occupied leaves with their attributes (num_classes for the label posterior).
  std::vector<OctreeVoxel> OccupiedVoxels() const;
  size_t num_nodes() const;
  size_t num_leaves() const;
  size_t MemoryBytes() const;
  int num_classes() const { return semantic_.num_classes; }

  // A 2D occupancy grid of the height band [z_min_m, z_max_m] as ROS map_server reads it: pgm_path
  // (binary PGM, one pixel per leaf column over the map's x / y extent, row 0 at the largest y;
  // occupied 0 where any cell of the column in the band is occupied, else free 254 where any is
  // free, else unknown 205) and yaml_path (image, resolution, origin, negate 0, occupied_thresh
  // 0.65, free_thresh 0.196).
  Status SaveSlice(const std::filesystem::path& pgm_path, const std::filesystem::path& yaml_path, double z_min_m,
                   double z_max_m) const;

  // map.ot: OctoMap's .ot format with tree id "SemslamSemanticOcTree" (readable by Load, not by
  // octovis: use SaveColorTree for it).
  Status Save(const std::filesystem::path& path) const;
  static Expected<SemanticOctree> Load(const std::filesystem::path& path, const SemanticOptions& semantic);
  // octomap::ColorOcTree (.ot) with the same occupancy: colour = the label's colour from
  // label_set when semantic_colors (leaves without labels keep their RGB), else RGB.
  Status SaveColorTree(const std::filesystem::path& path, bool semantic_colors, const LabelSet& label_set) const;

 private:
  struct Impl;
  OctreeOptions options_;
  SemanticOptions semantic_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semslam::mapping
