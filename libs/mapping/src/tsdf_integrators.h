// The integrator classes behind TsdfIntegratorBase (not installed: callers get them from
// MakeTsdfIntegrator by the options' type).
#pragma once

#include <memory>
#include <mutex>
#include <vector>

#include <Eigen/Core>

#include "integrator_internal.h"
#include "semslam/mapping/integrator.h"

namespace semslam::mapping::internal {

// KinectFusion / Open3D style: the blocks the band segments of every 4th pixel cross are collected,
// then every voxel of those blocks is projected into the depth image (AVX2 when available and
// IntegratorOptions::use_simd, else a scalar loop). Blocks the map does not have yet are fused into
// a scratch block and kept only when a voxel lands inside the band.
class ProjectiveTsdfIntegrator final : public TsdfIntegratorBase {
 public:
  ProjectiveTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic);

 protected:
  void IntegrateFrame(const FrameContext& c, TsdfMap* map, IntegrationStats* stats) override;
};

// One ray of a ray-casting integrator: world point, pixel it came from (attributes), depth and
// base weight (bundled rays weigh the sum of their pixels).
struct Ray {
  Eigen::Vector3f point;
  int pixel;
  float depth;
  float weight;  // base measurement weight (before the drop-off)
};

// Voxblox-style ray casting: the blocks around every point are allocated, every ray walks the
// voxels of its band (or, with carving, from the minimum depth) on the voxel grid, and newly
// allocated blocks that received nothing are dropped again. Subclasses choose the rays.
class RayCastingTsdfIntegrator : public TsdfIntegratorBase {
 protected:
  RayCastingTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic);
  void IntegrateFrame(const FrameContext& c, TsdfMap* map, IntegrationStats* stats) final;
  // The rays of this frame.
  virtual std::vector<Ray> BuildRays(const FrameContext& c) = 0;
  // The per-frame set of visited voxels that cuts rays short (fast), or null.
  virtual ApproxKeySet* CollisionSet() { return nullptr; }
  // One ray per valid pixel, in pixel order; keep(point) may drop one.
  template <typename Keep>
  static std::vector<Ray> PixelRays(const FrameContext& c, Keep&& keep);

 private:
  size_t CastRays(const FrameContext& c, const std::vector<Ray>& rays, const TsdfMap& map);
  std::vector<std::mutex> locks_;
};

// Every valid pixel casts a ray through the band (Voxblox "simple").
class SimpleTsdfIntegrator final : public RayCastingTsdfIntegrator {
 public:
  SimpleTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic);

 protected:
  std::vector<Ray> BuildRays(const FrameContext& c) override;
};

// Pixels whose points fall into the same voxel (and carry the same label) are bundled into one
// ray at their weighted mean point with the summed weight (Voxblox "merged").
class MergedTsdfIntegrator final : public RayCastingTsdfIntegrator {
 public:
  MergedTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic);

 protected:
  std::vector<Ray> BuildRays(const FrameContext& c) override;
};

// Rays start only from the first point per (voxel / start_voxel_subsampling) cell, are cast from
// behind the surface towards the camera and stop after max_consecutive_ray_collisions voxels that
// other rays already visited in this frame (Voxblox "fast").
class FastTsdfIntegrator final : public RayCastingTsdfIntegrator {
 public:
  FastTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic);

 protected:
  std::vector<Ray> BuildRays(const FrameContext& c) override;
  ApproxKeySet* CollisionSet() override;

 private:
  std::unique_ptr<ApproxKeySet> start_set_;
  std::unique_ptr<ApproxKeySet> observed_set_;
};

}  // namespace semslam::mapping::internal
