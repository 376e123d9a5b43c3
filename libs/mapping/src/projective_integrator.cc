// The projective TSDF integrator (KinectFusion / Open3D style) with its scalar and AVX2 kernels.
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <utility>

#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "semslam/core/check.h"
#include "semslam/core/timer.h"
#include "tsdf_integrators.h"

namespace semslam::mapping::internal {

namespace {

// Points of every 4th pixel in both directions collect the blocks (Open3D's depth_sampling_stride).
constexpr int kBlockCollectionStride = 4;

// Per-frame constants of the projective voxel update.
struct ProjectiveKernel {
  explicit ProjectiveKernel(const FrameContext& c)
      : weighting(&c.weighting), update(c), camera(&c.frame->input->camera) {
    const PreparedFrame& f = *c.frame;
    const Camera& cam = *camera;
    distorted = cam.HasDistortion();
    fx = static_cast<float>(cam.fx);
    fy = static_cast<float>(cam.fy);
    cx = static_cast<float>(cam.cx);
    cy = static_cast<float>(cam.cy);
    inv_fx = static_cast<float>(1.0 / cam.fx);
    inv_fy = static_cast<float>(1.0 / cam.fy);
    min_z = static_cast<float>(c.options->min_depth_m) * 0.5f;
    w = f.width;
    max_u = f.width - 0.5f;
    max_v = f.height - 0.5f;
    vs = c.voxel_size;
    trunc = c.truncation;
    depth = f.depth;
    ray_norm = f.ray_norm;
  }

  const TsdfWeighting* weighting;
  VoxelUpdater update;
  const Camera* camera;
  bool distorted = false;
  float fx = 0, fy = 0, cx = 0, cy = 0, inv_fx = 0, inv_fy = 0;
  float min_z = 0, max_u = 0, max_v = 0;
  float vs = 0, trunc = 0;
  int w = 0;
  const float* depth = nullptr;     // valid depth per pixel (0 = none)
  const float* ray_norm = nullptr;  // |ray| per pixel (the scalar loop; AVX2 computes it)
};

struct BlockUpdateResult {
  size_t updates = 0;
  bool any_update = false, any_band = false;
};

// The pixel voxel centre p (camera frame) projects to, or -1 outside the image / behind.
inline int ProjectToPixel(const ProjectiveKernel& k, const Eigen::Vector3f& p) {
  int ui, vi;
  if (!k.distorted) {
    const float inv_z = 1.0f / p.z();
    const float u = k.fx * p.x() * inv_z + k.cx, v = k.fy * p.y() * inv_z + k.cy;
    if (!(u > -0.5f && v > -0.5f && u < k.max_u && v < k.max_v)) return -1;
    ui = static_cast<int>(u + 0.5f);
    vi = static_cast<int>(v + 0.5f);
  } else {
    const auto uv = k.camera->Project(p.cast<double>());
    if (!uv) return -1;
    if (!((*uv).x() > -0.5 && (*uv).y() > -0.5 && (*uv).x() < k.max_u && (*uv).y() < k.max_v)) return -1;
    ui = static_cast<int>((*uv).x() + 0.5);
    vi = static_cast<int>((*uv).y() + 0.5);
  }
  return vi * k.w + ui;
}

// Scalar projective update of one block whose voxel (0, 0, 0) centre is `base` in the camera
// frame; step_* are one voxel along the world axes, in the camera frame.
BlockUpdateResult UpdateBlockScalar(const ProjectiveKernel& k, const Eigen::Vector3f& base,
                                    const Eigen::Vector3f& step_x, const Eigen::Vector3f& step_y,
                                    const Eigen::Vector3f& step_z, TsdfVoxel* voxels, SemanticVoxel* sem) {
  BlockUpdateResult r;
  for (int z = 0; z < kBlockSize; ++z) {
    for (int y = 0; y < kBlockSize; ++y) {
      const Eigen::Vector3f row = base + step_z * static_cast<float>(z) + step_y * static_cast<float>(y);
      const int row_offset = LinearVoxelIndex(0, y, z);
      for (int x = 0; x < kBlockSize; ++x) {
        const Eigen::Vector3f p = row + step_x * static_cast<float>(x);
        const float pz = p.z();
        if (pz <= k.min_z) continue;
        const int pixel = ProjectToPixel(k, p);
        if (pixel < 0) continue;
        const float d = k.depth[pixel];
        if (d <= 0.0f) continue;
        const float sdf = (d - pz) * k.ray_norm[pixel];
        if (sdf < -k.trunc) continue;
        const float weight = k.weighting->ApplyDropoffByReciprocal(k.weighting->BaseWeight(d), sdf);
        if (!(weight > 0.0f)) continue;
        r.any_band |=
            k.update.Apply(voxels[row_offset + x], sdf, weight, pixel, sem != nullptr ? sem + row_offset + x : nullptr);
        r.any_update = true;
        ++r.updates;
      }
    }
  }
  return r;
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SEMSLAM_MAPPING_AVX2 1
// The same update, one row of 8 voxels (kBlockSize) at a time: projection, bounds, depth lookups
// (gathers), the band test and the weight (TsdfWeighting's base weight and reciprocal drop-off,
// lane by lane) in AVX2; the voxels that receive a measurement are then updated one by one with the
// shared VoxelUpdater. Pinhole cameras only.
static_assert(kBlockSize == 8, "the AVX2 kernel processes one 8-voxel row per register");
__attribute__((target("avx2,fma"))) BlockUpdateResult UpdateBlockAvx2(
    const ProjectiveKernel& k, const Eigen::Vector3f& base, const Eigen::Vector3f& step_x,
    const Eigen::Vector3f& step_y, const Eigen::Vector3f& step_z, TsdfVoxel* voxels, SemanticVoxel* sem) {
  BlockUpdateResult r;
  const bool constant_weight = k.weighting->constant_base(), dropoff = k.weighting->dropoff();
  const __m256 iota = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 x0 = _mm256_fmadd_ps(iota, _mm256_set1_ps(step_x.x()), _mm256_set1_ps(base.x()));
  const __m256 y0 = _mm256_fmadd_ps(iota, _mm256_set1_ps(step_x.y()), _mm256_set1_ps(base.y()));
  const __m256 z0 = _mm256_fmadd_ps(iota, _mm256_set1_ps(step_x.z()), _mm256_set1_ps(base.z()));
  const __m256 min_z = _mm256_set1_ps(k.min_z), one = _mm256_set1_ps(1.0f), half = _mm256_set1_ps(0.5f);
  const __m256 neg_half = _mm256_set1_ps(-0.5f), max_u = _mm256_set1_ps(k.max_u), max_v = _mm256_set1_ps(k.max_v);
  const __m256 fx = _mm256_set1_ps(k.fx), fy = _mm256_set1_ps(k.fy), cx = _mm256_set1_ps(k.cx),
               cy = _mm256_set1_ps(k.cy);
  const __m256 neg_trunc = _mm256_set1_ps(-k.trunc), trunc = _mm256_set1_ps(k.trunc), zero = _mm256_setzero_ps();
  const __m256 dropoff_start = _mm256_set1_ps(k.weighting->dropoff_start());
  const __m256 dropoff_slope = _mm256_set1_ps(k.weighting->dropoff_slope());
  const __m256i width = _mm256_set1_epi32(k.w);
  const __m256 inv_fx = _mm256_set1_ps(k.inv_fx), inv_fy = _mm256_set1_ps(k.inv_fy);
  alignas(32) float sdf_lane[8], weight_lane[8];
  alignas(32) int pixel_lane[8];
  for (int z = 0; z < kBlockSize; ++z) {
    for (int y = 0; y < kBlockSize; ++y) {
      const Eigen::Vector3f off = step_z * static_cast<float>(z) + step_y * static_cast<float>(y);
      const __m256 pz = _mm256_add_ps(z0, _mm256_set1_ps(off.z()));
      __m256 valid = _mm256_cmp_ps(pz, min_z, _CMP_GT_OQ);
      if (_mm256_movemask_ps(valid) == 0) continue;
      const __m256 px = _mm256_add_ps(x0, _mm256_set1_ps(off.x()));
      const __m256 py = _mm256_add_ps(y0, _mm256_set1_ps(off.y()));
      const __m256 inv_z = _mm256_div_ps(one, pz);
      const __m256 u = _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(fx, px), inv_z), cx);
      const __m256 v = _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(fy, py), inv_z), cy);
      valid = _mm256_and_ps(valid, _mm256_cmp_ps(u, neg_half, _CMP_GT_OQ));
      valid = _mm256_and_ps(valid, _mm256_cmp_ps(v, neg_half, _CMP_GT_OQ));
      valid = _mm256_and_ps(valid, _mm256_cmp_ps(u, max_u, _CMP_LT_OQ));
      valid = _mm256_and_ps(valid, _mm256_cmp_ps(v, max_v, _CMP_LT_OQ));
      if (_mm256_movemask_ps(valid) == 0) continue;
      const __m256i ui = _mm256_cvttps_epi32(_mm256_add_ps(u, half));
      const __m256i vi = _mm256_cvttps_epi32(_mm256_add_ps(v, half));
      // Lanes outside the image read pixel 0 (masked out below).
      const __m256i pixel =
          _mm256_and_si256(_mm256_add_epi32(_mm256_mullo_epi32(vi, width), ui), _mm256_castps_si256(valid));
      const __m256 d = _mm256_i32gather_ps(k.depth, pixel, 4);
      valid = _mm256_and_ps(valid, _mm256_cmp_ps(d, zero, _CMP_GT_OQ));
      // |ray| of the pinhole pixel (ui, vi): ray = ((ui - cx) / fx, (vi - cy) / fy, 1).
      const __m256 rx = _mm256_mul_ps(_mm256_sub_ps(_mm256_cvtepi32_ps(ui), cx), inv_fx);
      const __m256 ry = _mm256_mul_ps(_mm256_sub_ps(_mm256_cvtepi32_ps(vi), cy), inv_fy);
      const __m256 norm = _mm256_sqrt_ps(_mm256_fmadd_ps(rx, rx, _mm256_fmadd_ps(ry, ry, one)));
      const __m256 sdf = _mm256_mul_ps(_mm256_sub_ps(d, pz), norm);
      valid = _mm256_and_ps(valid, _mm256_cmp_ps(sdf, neg_trunc, _CMP_GE_OQ));
      __m256 weight = constant_weight ? one : _mm256_div_ps(one, _mm256_mul_ps(d, d));
      if (dropoff) {
        const __m256 behind = _mm256_cmp_ps(sdf, dropoff_start, _CMP_LT_OQ);
        const __m256 scaled = _mm256_mul_ps(weight, _mm256_mul_ps(_mm256_add_ps(trunc, sdf), dropoff_slope));
        weight = _mm256_blendv_ps(weight, scaled, behind);
      }
      valid = _mm256_and_ps(valid, _mm256_cmp_ps(weight, zero, _CMP_GT_OQ));
      unsigned mask = static_cast<unsigned>(_mm256_movemask_ps(valid));
      if (mask == 0) continue;
      _mm256_store_ps(sdf_lane, sdf);
      _mm256_store_ps(weight_lane, weight);
      _mm256_store_si256(reinterpret_cast<__m256i*>(pixel_lane), pixel);
      const int row_offset = LinearVoxelIndex(0, y, z);
      r.any_update = true;
      r.updates += static_cast<size_t>(__builtin_popcount(mask));
      for (; mask != 0; mask &= mask - 1) {
        const int x = __builtin_ctz(mask);
        r.any_band |= k.update.Apply(voxels[row_offset + x], sdf_lane[x], weight_lane[x], pixel_lane[x],
                                     sem != nullptr ? sem + row_offset + x : nullptr);
      }
    }
  }
  return r;
}

bool CpuHasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}
#endif

// The world -> camera transform of voxel centres: block origins and one-voxel steps.
struct VoxelGridInCamera {
  Eigen::Matrix3f R;
  Eigen::Vector3f t, step_x, step_y, step_z;
  float vs;
  // Centre of voxel (0, 0, 0) of block `b`, camera frame.
  Eigen::Vector3f BlockBase(const BlockIndex& b) const {
    const Eigen::Vector3f origin((b.x * kBlockSize + 0.5f) * vs, (b.y * kBlockSize + 0.5f) * vs,
                                 (b.z * kBlockSize + 0.5f) * vs);
    return R * origin + t;
  }
};

VoxelGridInCamera MakeVoxelGridInCamera(const FrameContext& c) {
  VoxelGridInCamera g;
  g.R = c.cam_from_world_R;
  g.t = c.cam_from_world_t;
  g.vs = c.voxel_size;
  g.step_x = g.R.col(0) * g.vs;
  g.step_y = g.R.col(1) * g.vs;
  g.step_z = g.R.col(2) * g.vs;
  return g;
}

// Blocks in the image order of their centres' projections (16-pixel tiles, row by row), so that
// consecutive blocks read neighbouring depth and colour pixels (cache hits).
std::vector<uint32_t> BlockVisitOrder(const ProjectiveKernel& k, const VoxelGridInCamera& g,
                                      const std::vector<BlockIndex>& indices) {
  std::vector<std::pair<uint64_t, uint32_t>> keyed(indices.size());
  const float half_block = 0.5f * (kBlockSize - 1);
  const Eigen::Vector3f centre_offset = (g.step_x + g.step_y + g.step_z) * half_block;
  for (size_t i = 0; i < indices.size(); ++i) {
    const BlockIndex& b = indices[i];
    const Eigen::Vector3f p = g.R * Eigen::Vector3f((b.x * kBlockSize + 0.5f) * g.vs, (b.y * kBlockSize + 0.5f) * g.vs,
                                                    (b.z * kBlockSize + 0.5f) * g.vs) +
                              g.t + centre_offset;
    uint64_t key = ~uint64_t{0} >> 32;
    if (p.z() > 1e-6f) {
      const float u = std::clamp(k.fx * p.x() / p.z() + k.cx, 0.0f, k.max_u);
      const float v = std::clamp(k.fy * p.y() / p.z() + k.cy, 0.0f, k.max_v);
      key = static_cast<uint64_t>(static_cast<int>(v) / 16) * 4096 + static_cast<uint64_t>(static_cast<int>(u) / 16);
    }
    keyed[i] = {key, static_cast<uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<uint32_t> order(indices.size());
  for (size_t i = 0; i < keyed.size(); ++i) order[i] = keyed[i].second;
  return order;
}

// An empty scratch block for index `index` (reused per thread).
Block* ResetScratch(std::unique_ptr<Block>* s, const BlockIndex& index, bool semantic) {
  if (!*s) *s = std::make_unique<Block>();
  std::fill((*s)->voxels.begin(), (*s)->voxels.end(), TsdfVoxel{});
  if (semantic) {
    (*s)->EnsureSemantic();
    std::fill((*s)->semantic->begin(), (*s)->semantic->end(), SemanticVoxel{});
  }
  (*s)->index = index;
  (*s)->updated = false;
  return s->get();
}

// A copy of a scratch block to keep in the map.
std::unique_ptr<Block> KeepScratch(const Block& scratch, bool semantic) {
  auto kept = std::make_unique<Block>();
  kept->index = scratch.index;
  kept->voxels = scratch.voxels;
  if (semantic) {
    kept->EnsureSemantic();
    *kept->semantic = *scratch.semantic;
  }
  kept->updated = true;
  return kept;
}

// Projective update of every voxel of the given blocks. blocks[i] may be null for a block the map
// does not have yet: it is then fused into a scratch block, and only when a voxel lands inside the
// band (or, with carving, anywhere) is it kept in created[i], so that blocks the band does not reach
// cost no allocation. Returns the voxel updates.
size_t UpdateBlocks(const FrameContext& c, const std::vector<BlockIndex>& indices, const std::vector<Block*>& blocks,
                    bool semantic, std::vector<std::unique_ptr<Block>>* created) {
  const ProjectiveKernel k(c);
#ifdef SEMSLAM_MAPPING_AVX2
  const bool simd = !k.distorted && c.options->use_simd && CpuHasAvx2();
#endif
  const VoxelGridInCamera g = MakeVoxelGridInCamera(c);
  created->resize(blocks.size());
  const std::vector<uint32_t> order = BlockVisitOrder(k, g, indices);
  tbb::combinable<size_t> updates([] { return size_t{0}; });
  tbb::enumerable_thread_specific<std::unique_ptr<Block>> scratch;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks.size(), 4), [&](const tbb::blocked_range<size_t>& range) {
    size_t& count = updates.local();
    for (size_t oi = range.begin(); oi < range.end(); ++oi) {
      const size_t bi = order[oi];
      Block& block = blocks[bi] != nullptr ? *blocks[bi] : *ResetScratch(&scratch.local(), indices[bi], semantic);
      const Eigen::Vector3f base = g.BlockBase(indices[bi]);
      TsdfVoxel* const voxels = block.voxels.data();
      SemanticVoxel* const sem = (semantic && c.frame->semantic && block.semantic) ? block.semantic->data() : nullptr;
      BlockUpdateResult r;
#ifdef SEMSLAM_MAPPING_AVX2
      if (simd)
        r = UpdateBlockAvx2(k, base, g.step_x, g.step_y, g.step_z, voxels, sem);
      else
#endif
        r = UpdateBlockScalar(k, base, g.step_x, g.step_y, g.step_z, voxels, sem);
      count += r.updates;
      if (r.any_update) block.updated = true;
      if (blocks[bi] == nullptr && (r.any_band || (r.any_update && c.options->space_carving)))
        (*created)[bi] = KeepScratch(block, semantic);
    }
  });
  return updates.combine(std::plus<size_t>());
}

}  // namespace

ProjectiveTsdfIntegrator::ProjectiveTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic)
    : TsdfIntegratorBase(std::move(options), semantic) {
  SEMSLAM_CHECK(this->options().type == IntegratorType::kProjective);
}

void ProjectiveTsdfIntegrator::IntegrateFrame(const FrameContext& c, TsdfMap* map, IntegrationStats* stats) {
  Stopwatch watch;
  const bool semantic = c.frame->semantic;
  const std::vector<BlockIndex> touched = BandBlocksAlongRays(c, *map, kBlockCollectionStride);
  stats->blocks_touched = touched.size();
  // Existing blocks are updated in place; missing ones only materialize when the band reaches them.
  std::vector<Block*> blocks(touched.size(), nullptr);
  for (size_t i = 0; i < touched.size(); ++i) {
    blocks[i] = map->FindBlock(touched[i]);
    if (blocks[i] != nullptr && semantic) blocks[i]->EnsureSemantic();
  }
  stats->allocate_ms = watch.ElapsedMs();
  watch.Restart();
  std::vector<std::unique_ptr<Block>> created;
  stats->voxel_updates = UpdateBlocks(c, touched, blocks, semantic, &created);
  for (size_t i = 0; i < touched.size(); ++i) {
    if (!created[i]) continue;
    Block* b = map->AllocateBlock(touched[i]);
    b->voxels = created[i]->voxels;
    b->semantic = std::move(created[i]->semantic);
    b->updated = true;
    ++stats->blocks_kept_new;
  }
  stats->update_ms = watch.ElapsedMs();
}

}  // namespace semslam::mapping::internal
