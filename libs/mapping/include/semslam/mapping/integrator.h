// TSDF integrators: fuse one depth image (with optional colour, labels, confidences, label
// distributions and instances) seen from a known pose into a TsdfMap. One interface
// (TsdfIntegratorBase: shared frame checks, depth preparation, weighting and voxel update), one
// class per method (Voxblox's TsdfIntegratorBase with its Simple/Merged/Fast integrators and nvblox's
// projective integrator are the models), made by MakeTsdfIntegrator from IntegratorOptions::type:
//   simple      every valid pixel casts a ray through the truncation band (Voxblox "simple")
//   merged      pixels whose points fall into the same voxel (and carry the same label) are
//               bundled into one weighted ray (Voxblox "merged")
//   fast        rays start only from the first point per sub-voxel and stop after running into
//               voxels other rays already updated in this frame (Voxblox "fast")
//   projective  the blocks the truncation band touches are collected, then every voxel of those
//               blocks is projected into the depth image (KinectFusion / Open3D style); the
//               default and the fastest.
// All four are multi-threaded (TBB); the ray casters' maps depend on the order rays update a voxel,
// so they repeat bit for bit only with num_threads = 1 (projective maps always do). Signed distances are positive in front of the surface; the
// measurement weight is TsdfWeighting's (weighting.h); the ray casters walk rays with
// GridRayTraversal (ray_traversal.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"
#include "semslam/mapping/semantic.h"
#include "semslam/mapping/tsdf_map.h"
#include "semslam/mapping/weighting.h"

namespace semslam::mapping {

enum class IntegratorType { kSimple, kMerged, kFast, kProjective };
const char* IntegratorTypeName(IntegratorType type);
Expected<IntegratorType> ParseIntegratorType(const std::string& name);  // "simple", "merged", ...

struct IntegratorOptions {
  IntegratorType type = IntegratorType::kProjective;
  // Truncation band half-width. truncation_m > 0 wins; otherwise truncation_voxels * voxel size.
  double truncation_m = 0.0;
  double truncation_voxels = 4.0;
  // Depths outside [min_depth_m, max_depth_m] are ignored.
  double min_depth_m = 0.1;
  double max_depth_m = 5.0;
  // Voxel weights saturate here (bounded memory of old observations).
  float max_weight = 10000.0f;
  // Base weight of a measurement (TsdfWeighting, weighting.h).
  WeightingMode weighting = WeightingMode::kConstant;
  // Behind the surface the weight decays linearly from 1 at -1 voxel to 0 at -truncation
  // (Voxblox's weight drop-off), which keeps thin objects from being eaten by far rays.
  bool weight_dropoff = true;
  // Also update the free space between the camera and the band (voxels there get +truncation):
  // removes spurious surfaces from moving objects and noise at the cost of many more voxels.
  bool space_carving = false;
  // Pixels whose label is one of these classes are not fused at all (dynamic classes such as
  // person). Needs a label image.
  std::vector<uint16_t> skip_classes;
  // TBB worker threads; 0 = all hardware threads.
  int num_threads = 0;
  // projective: project 8 voxels at a time with AVX2 when the CPU has it (checked at run time);
  // false = the portable scalar loop (same results up to float rounding at pixel borders).
  bool use_simd = true;
  // fast: points are subsampled to one per (voxel / start_voxel_subsampling) cell, and a ray
  // stops after this many consecutive voxels that other rays already updated in this frame.
  double start_voxel_subsampling = 2.0;
  int max_consecutive_ray_collisions = 2;

  Status Check() const;
  double TruncationMetres(double voxel_size_m) const {
    return truncation_m > 0.0 ? truncation_m : truncation_voxels * voxel_size_m;
  }
};

// Per-pixel label distributions (e.g. the segmenter's top-k softmax): `k` entries per pixel.
struct LabelDistributionImage {
  int width = 0, height = 0, k = 0;
  std::vector<LabelProbability> entries;  // (y * width + x) * k + j
  bool empty() const { return entries.empty(); }
  const LabelProbability* at(int x, int y) const { return entries.data() + (static_cast<size_t>(y) * width + x) * k; }
};

// One frame to fuse. Images other than depth are optional (null); when present they must have the
// depth image's size (colour may differ in size: it is then sampled at the scaled pixel).
struct FrameInput {
  const DepthImage* depth = nullptr;  // metres, 0 = invalid
  const ColorImage* color = nullptr;
  const LabelImage* labels = nullptr;                     // class ids
  const ConfidenceImage* confidence = nullptr;            // in [0, 1], per label pixel
  const LabelDistributionImage* distributions = nullptr;  // overrides labels/confidence for the
                                                          // semantic update (labels still skip)
  const LabelImage* instances = nullptr;                  // 0 = none
  Camera camera;                                          // intrinsics of the depth image
  Rigid3d world_from_cam;
};

// The depth filter of every map fused from depth images (fuse_tsdf's integrators, fuse_octree):
// out[i] = depth[i] when it lies in [min_depth_m, max_depth_m] (false for NaN) and, when labels is
// given, its class is not one of skip_classes; else 0. out has depth.num_pixels() entries.
struct DepthFilterCounts {
  size_t valid = 0;    // pixels kept
  size_t skipped = 0;  // in range but of a skipped class
};
DepthFilterCounts FilterDepth(const DepthImage& depth, const LabelImage* labels, double min_depth_m,
                              double max_depth_m, const std::vector<uint16_t>& skip_classes, float* out);

struct IntegrationStats {
  size_t valid_pixels = 0;    // depth in range and not skipped
  size_t skipped_pixels = 0;  // dropped because of skip_classes
  size_t blocks_touched = 0;
  size_t voxel_updates = 0;
  size_t rays = 0;             // rays cast (ray-casting integrators)
  size_t blocks_kept_new = 0;  // newly allocated blocks that received a surface update
  // Wall time of the stages: per-pixel preparation, block allocation, voxel updates.
  double prepare_ms = 0.0, allocate_ms = 0.0, update_ms = 0.0;
};

namespace internal {
struct FrameContext;
class FramePreparer;
}  // namespace internal

// The interface every integrator implements. Integrate checks the frame, prepares the depth image
// (valid range, skipped classes, pixel rays, colour lookup), sets up the map's semantic layer and
// truncation, and hands the prepared frame to the integrator's IntegrateFrame inside a TBB arena of
// options().num_threads threads.
class TsdfIntegratorBase {
 public:
  virtual ~TsdfIntegratorBase();
  TsdfIntegratorBase(const TsdfIntegratorBase&) = delete;
  TsdfIntegratorBase& operator=(const TsdfIntegratorBase&) = delete;

  IntegratorType type() const { return options_.type; }
  const IntegratorOptions& options() const { return options_; }
  const SemanticOptions& semantic_options() const { return semantic_; }

  // Checks the frame (sizes, camera) and fuses it. Blocks that change are flagged updated.
  // map must not be null (SEMSLAM_CHECK).
  Expected<IntegrationStats> Integrate(const FrameInput& frame, TsdfMap* map);

 protected:
  TsdfIntegratorBase(IntegratorOptions options, SemanticOptions semantic);
  // Fuses one checked, prepared frame with at least one valid pixel. Sets blocks_touched, rays,
  // voxel_updates, blocks_kept_new, allocate_ms and update_ms of stats.
  virtual void IntegrateFrame(const internal::FrameContext& frame, TsdfMap* map, IntegrationStats* stats) = 0;

 private:
  Status CheckFrame(const FrameInput& in) const;
  Status PrepareMap(bool semantic, TsdfMap* map) const;

  IntegratorOptions options_;
  SemanticOptions semantic_;
  std::unique_ptr<internal::FramePreparer> preparer_;
};

// The integrator options.type names.
std::unique_ptr<TsdfIntegratorBase> MakeTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic = {});

// The entry point callers hold by value: owns the integrator MakeTsdfIntegrator makes for the
// options' type and forwards to it.
class TsdfIntegrator {
 public:
  TsdfIntegrator(IntegratorOptions options, SemanticOptions semantic = {});
  ~TsdfIntegrator();
  TsdfIntegrator(const TsdfIntegrator&) = delete;
  TsdfIntegrator& operator=(const TsdfIntegrator&) = delete;

  const IntegratorOptions& options() const { return impl_->options(); }
  const SemanticOptions& semantic_options() const { return impl_->semantic_options(); }
  TsdfIntegratorBase& integrator() { return *impl_; }

  // Checks the frame (sizes, camera) and fuses it. Blocks that change are flagged updated.
  Expected<IntegrationStats> Integrate(const FrameInput& frame, TsdfMap* map) { return impl_->Integrate(frame, map); }

 private:
  std::unique_ptr<TsdfIntegratorBase> impl_;
};

}  // namespace semslam::mapping
