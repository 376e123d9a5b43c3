// The ray-casting TSDF integrators (Voxblox's simple, merged and fast).
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "semslam/core/check.h"
#include "semslam/core/timer.h"
#include "semslam/mapping/ray_traversal.h"
#include "tsdf_integrators.h"

namespace semslam::mapping::internal {

namespace {

constexpr int kNumLocks = 4096;

// Allocates the touched blocks; returns them and marks which ones are new.
std::vector<Block*> AllocateBlocks(const std::vector<BlockIndex>& indices, bool semantic, TsdfMap* map,
                                   std::vector<uint8_t>* is_new) {
  std::vector<Block*> blocks;
  blocks.reserve(indices.size());
  is_new->assign(indices.size(), 0);
  for (size_t i = 0; i < indices.size(); ++i) {
    Block* b = map->FindBlock(indices[i]);
    if (b == nullptr) {
      b = map->AllocateBlock(indices[i]);
      (*is_new)[i] = 1;
    }
    if (semantic) b->EnsureSemantic();
    blocks.push_back(b);
  }
  return blocks;
}

// Casts the rays of one frame into already allocated blocks (one lock per block hash bucket).
class RayCaster {
 public:
  RayCaster(const FrameContext& c, const TsdfMap& map, std::vector<std::mutex>* locks, ApproxKeySet* observed)
      : c_(c), map_(map), locks_(*locks), update_(c), observed_(observed),
        max_collisions_(c.options->max_consecutive_ray_collisions) {}

  // Casts one ray; returns voxel updates.
  size_t Cast(const Ray& ray) const {
    const Eigen::Vector3f origin = c_.world_from_cam_t;
    Eigen::Vector3f dir = ray.point - origin;
    const float len = dir.norm();
    if (len <= 0.0f) return 0;
    dir /= len;
    const float trunc = c_.truncation;
    const Eigen::Vector3f end = ray.point + dir * trunc;
    Eigen::Vector3f start;
    if (c_.options->space_carving) {
      const float ray_scale = len / ray.depth;  // |ray| of the pixel
      start = origin + dir * static_cast<float>(c_.options->min_depth_m) * ray_scale;
    } else {
      start = ray.point - dir * std::min(trunc, len);
    }
    // The fast integrator casts from behind the surface towards the camera so that the part it
    // may cut short is free space.
    const bool reverse = observed_ != nullptr;
    const Eigen::Vector3d a = (reverse ? end : start).cast<double>();
    const Eigen::Vector3d b = (reverse ? start : end).cast<double>();
    size_t updates = 0;
    int collisions = 0;
    LockedBlock held;
    for (GridRayTraversal it(a, b, static_cast<double>(c_.voxel_size)); !it.done(); it.Next()) {
      const int ix = it.x(), iy = it.y(), iz = it.z();
      if (observed_ != nullptr) {
        if (!observed_->Insert(PackKey(ix, iy, iz))) {
          if (++collisions > max_collisions_) break;
        } else {
          collisions = 0;
        }
      }
      const BlockIndex bi{FloorDiv(ix, kBlockSize), FloorDiv(iy, kBlockSize), FloorDiv(iz, kBlockSize)};
      Block* block = held.Switch(bi, map_, locks_);
      if (block == nullptr) continue;  // outside the allocated set (cannot happen for band voxels)
      updates += UpdateVoxel(ray, dir, ix, iy, iz, bi, block) ? 1 : 0;
    }
    return updates;
  }

 private:
  // The block of the current voxel, locked while the ray is inside it.
  struct LockedBlock {
    Block* block = nullptr;
    BlockIndex index{std::numeric_limits<int>::min(), 0, 0};
    std::mutex* lock = nullptr;
    Block* Switch(const BlockIndex& bi, const TsdfMap& map, std::vector<std::mutex>& locks) {
      if (bi == index) return block;
      Release();
      index = bi;
      block = const_cast<Block*>(map.FindBlock(bi));
      if (block == nullptr) return nullptr;
      lock = &locks[BlockIndexHash()(bi) % kNumLocks];
      lock->lock();
      return block;
    }
    void Release() {
      if (lock != nullptr) lock->unlock();
      lock = nullptr;
    }
    ~LockedBlock() { Release(); }
  };

  // Fuses the ray's measurement into voxel (ix, iy, iz) of `block`; false when it got none.
  bool UpdateVoxel(const Ray& ray, const Eigen::Vector3f& dir, int ix, int iy, int iz, const BlockIndex& bi,
                   Block* block) const {
    const Eigen::Vector3f center((ix + 0.5f) * c_.voxel_size, (iy + 0.5f) * c_.voxel_size, (iz + 0.5f) * c_.voxel_size);
    const float sdf = (ray.point - center).dot(dir);
    if (sdf < -c_.truncation) return false;
    const float w = c_.weighting.ApplyDropoff(ray.weight, sdf);
    if (!(w > 0.0f)) return false;
    const int lin = LinearVoxelIndex(ix - bi.x * kBlockSize, iy - bi.y * kBlockSize, iz - bi.z * kBlockSize);
    SemanticVoxel* sv = block->semantic ? &(*block->semantic)[lin] : nullptr;
    update_.Apply(block->voxels[lin], sdf, w, ray.pixel, sv);
    block->updated = true;
    return true;
  }

  const FrameContext& c_;
  const TsdfMap& map_;
  std::vector<std::mutex>& locks_;
  VoxelUpdater update_;
  ApproxKeySet* observed_;  // fast integrator: voxels other rays visited in this frame
  int max_collisions_;
};

}  // namespace

// ---- RayCastingTsdfIntegrator ------------------------------------------------------------------

RayCastingTsdfIntegrator::RayCastingTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic)
    : TsdfIntegratorBase(std::move(options), semantic), locks_(kNumLocks) {}

void RayCastingTsdfIntegrator::IntegrateFrame(const FrameContext& c, TsdfMap* map, IntegrationStats* stats) {
  Stopwatch watch;
  const std::vector<BlockIndex> touched = BandBlocksAroundPoints(c, *map);
  stats->blocks_touched = touched.size();
  std::vector<uint8_t> is_new;
  const std::vector<Block*> blocks = AllocateBlocks(touched, c.frame->semantic, map, &is_new);
  stats->allocate_ms = watch.ElapsedMs();
  watch.Restart();
  const std::vector<Ray> rays = BuildRays(c);
  stats->rays = rays.size();
  stats->voxel_updates = CastRays(c, rays, *map);
  // Blocks allocated for this frame that received nothing are dropped again.
  for (size_t i = 0; i < blocks.size(); ++i) {
    if (!is_new[i]) continue;
    if (blocks[i]->updated)
      ++stats->blocks_kept_new;
    else
      map->RemoveBlock(touched[i]);
  }
  stats->update_ms = watch.ElapsedMs();
}

size_t RayCastingTsdfIntegrator::CastRays(const FrameContext& c, const std::vector<Ray>& rays, const TsdfMap& map) {
  const RayCaster caster(c, map, &locks_, CollisionSet());
  tbb::combinable<size_t> updates([] { return size_t{0}; });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
    size_t& n = updates.local();
    for (size_t i = r.begin(); i < r.end(); ++i) n += caster.Cast(rays[i]);
  });
  return updates.combine(std::plus<size_t>());
}

template <typename Keep>
std::vector<Ray> RayCastingTsdfIntegrator::PixelRays(const FrameContext& c, Keep&& keep) {
  const PreparedFrame& f = *c.frame;
  std::vector<Ray> rays;
  rays.reserve(f.valid);
  for (size_t i = 0; i < f.num_pixels; ++i) {
    const float d = f.depth[i];
    if (d <= 0.0f) continue;
    const Eigen::Vector3f p = c.world_from_cam_R * (f.rays[i] * d) + c.world_from_cam_t;
    if (!keep(p)) continue;
    rays.push_back({p, static_cast<int>(i), d, c.weighting.BaseWeight(d)});
  }
  return rays;
}

// ---- Simple ------------------------------------------------------------------------------------

SimpleTsdfIntegrator::SimpleTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic)
    : RayCastingTsdfIntegrator(std::move(options), semantic) {
  SEMSLAM_CHECK(this->options().type == IntegratorType::kSimple);
}

std::vector<Ray> SimpleTsdfIntegrator::BuildRays(const FrameContext& c) {
  return PixelRays(c, [](const Eigen::Vector3f&) { return true; });
}

// ---- Merged ------------------------------------------------------------------------------------

MergedTsdfIntegrator::MergedTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic)
    : RayCastingTsdfIntegrator(std::move(options), semantic) {
  SEMSLAM_CHECK(this->options().type == IntegratorType::kMerged);
}

namespace {

// A valid pixel keyed by the voxel of its point and its label.
struct KeyedPixel {
  uint64_t key;
  uint32_t label;
  int pixel;
  bool operator<(const KeyedPixel& o) const {
    return key != o.key ? key < o.key : (label != o.label ? label < o.label : pixel < o.pixel);
  }
};

// The bundle keyed[s, e) (same voxel and label) as one ray: the weighted mean point and depth, the
// summed weight, and the attributes of the pixel nearest to the mean point.
Ray MergeBundle(const FrameContext& c, const std::vector<KeyedPixel>& keyed, size_t s, size_t e,
                const std::vector<Eigen::Vector3f>& points) {
  const float* d = c.frame->depth;
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  float wsum = 0.0f, dsum = 0.0f;
  for (size_t k = s; k < e; ++k) {
    const int px = keyed[k].pixel;
    const float w = c.weighting.BaseWeight(d[px]);
    sum += points[px] * w;
    dsum += d[px] * w;
    wsum += w;
  }
  const Eigen::Vector3f mean = sum / wsum;
  int best = keyed[s].pixel;
  float best_d2 = std::numeric_limits<float>::infinity();
  for (size_t k = s; k < e; ++k) {
    const float d2 = (points[keyed[k].pixel] - mean).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = keyed[k].pixel;
    }
  }
  return {mean, best, dsum / wsum, wsum};
}

}  // namespace

std::vector<Ray> MergedTsdfIntegrator::BuildRays(const FrameContext& c) {
  const PreparedFrame& f = *c.frame;
  const float* d = f.depth;
  const LabelImage* labels = f.input->labels;
  std::vector<KeyedPixel> keyed;
  keyed.reserve(f.valid);
  std::vector<Eigen::Vector3f> points(f.num_pixels);
  for (size_t i = 0; i < f.num_pixels; ++i) {
    if (d[i] <= 0.0f) continue;
    const Eigen::Vector3f p = c.world_from_cam_R * (f.rays[i] * d[i]) + c.world_from_cam_t;
    points[i] = p;
    const float inv = 1.0f / c.voxel_size;
    keyed.push_back({PackKey(static_cast<int>(std::floor(p.x() * inv)), static_cast<int>(std::floor(p.y() * inv)),
                             static_cast<int>(std::floor(p.z() * inv))),
                     labels != nullptr ? labels->data()[i] : 0u, static_cast<int>(i)});
  }
  tbb::parallel_sort(keyed.begin(), keyed.end());
  std::vector<Ray> rays;
  for (size_t s = 0; s < keyed.size();) {
    size_t e = s;
    while (e < keyed.size() && keyed[e].key == keyed[s].key && keyed[e].label == keyed[s].label) ++e;
    rays.push_back(MergeBundle(c, keyed, s, e, points));
    s = e;
  }
  return rays;
}

// ---- Fast --------------------------------------------------------------------------------------

FastTsdfIntegrator::FastTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic)
    : RayCastingTsdfIntegrator(std::move(options), semantic) {
  SEMSLAM_CHECK(this->options().type == IntegratorType::kFast);
}

std::vector<Ray> FastTsdfIntegrator::BuildRays(const FrameContext& c) {
  if (!start_set_) start_set_ = std::make_unique<ApproxKeySet>(18);
  start_set_->Clear();
  const float inv_sub = static_cast<float>(options().start_voxel_subsampling) / c.voxel_size;
  return PixelRays(c, [&](const Eigen::Vector3f& p) {
    return start_set_->Insert(PackKey(static_cast<int>(std::floor(p.x() * inv_sub)),
                                      static_cast<int>(std::floor(p.y() * inv_sub)),
                                      static_cast<int>(std::floor(p.z() * inv_sub))));
  });
}

ApproxKeySet* FastTsdfIntegrator::CollisionSet() {
  if (!observed_set_) observed_set_ = std::make_unique<ApproxKeySet>(20);
  observed_set_->Clear();
  return observed_set_.get();
}

}  // namespace semslam::mapping::internal
