// The blocks a frame's truncation band (or, with space carving, its rays) touches.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "integrator_internal.h"
#include "semslam/mapping/ray_traversal.h"

namespace semslam::mapping::internal {

namespace {

// Set of block indices (open addressing on packed keys, grows at half load).
class BlockSet {
 public:
  BlockSet() : slots_(1024, kEmpty), mask_(1023) {}
  void Insert(const BlockIndex& b) {
    const uint64_t key = PackKey(b.x, b.y, b.z);
    if (key == last_) return;  // consecutive inserts mostly repeat
    last_ = key;
    if (InsertKey(key) && 2 * size_ > slots_.size()) Grow();
  }
  template <typename Fn>
  void ForEach(Fn&& fn) const {
    for (uint64_t k : slots_)
      if (k != kEmpty) fn(Unpack(k));
  }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  static size_t Slot(uint64_t k) {
    k ^= k >> 29;
    k *= 0xBF58476D1CE4E5B9ULL;
    return static_cast<size_t>(k ^ (k >> 32));
  }
  bool InsertKey(uint64_t key) {
    for (size_t s = Slot(key) & mask_;; s = (s + 1) & mask_) {
      if (slots_[s] == key) return false;
      if (slots_[s] == kEmpty) {
        slots_[s] = key;
        ++size_;
        return true;
      }
    }
  }
  void Grow() {
    std::vector<uint64_t> old;
    old.swap(slots_);
    slots_.assign(old.size() * 2, kEmpty);
    mask_ = slots_.size() - 1;
    size_ = 0;
    for (uint64_t k : old)
      if (k != kEmpty) InsertKey(k);
  }
  static int Field(uint64_t k, int shift) {
    const int v = static_cast<int>((k >> shift) & 0x1FFFFF);
    return v >= (1 << 20) ? v - (1 << 21) : v;  // sign-extend 21 bits
  }
  static BlockIndex Unpack(uint64_t k) { return {Field(k, 42), Field(k, 21), Field(k, 0)}; }
  std::vector<uint64_t> slots_;
  size_t mask_;
  size_t size_ = 0;
  uint64_t last_ = kEmpty;
};

std::vector<BlockIndex> SortedUnique(std::vector<BlockIndex> all) {
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

// Calls per_pixel(ray, depth, BlockSet&) for every valid pixel of every `stride`-th row and column
// (in parallel, one set per thread) and returns the union of the sets. Pinhole rays are computed
// (no read of the strided ray table: cache misses); others looked up.
template <typename PerPixel>
std::vector<BlockIndex> CollectOverPixels(const FrameContext& c, int stride, PerPixel&& per_pixel) {
  const PreparedFrame& f = *c.frame;
  const Camera& cam = f.input->camera;
  const bool pinhole = !cam.HasDistortion();
  const float inv_fx = static_cast<float>(1.0 / cam.fx), inv_fy = static_cast<float>(1.0 / cam.fy);
  const float cx = static_cast<float>(cam.cx), cy = static_cast<float>(cam.cy);
  tbb::enumerable_thread_specific<BlockSet> local;
  const int rows = (f.height + stride - 1) / stride;
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 8), [&](const tbb::blocked_range<int>& range) {
    BlockSet& out = local.local();
    for (int r = range.begin(); r < range.end(); ++r) {
      const int y = r * stride;
      const size_t row = static_cast<size_t>(y) * f.width;
      const float ray_y = (static_cast<float>(y) - cy) * inv_fy;
      for (int x = 0; x < f.width; x += stride) {
        const float d = f.depth[row + x];
        if (d <= 0.0f) continue;
        const Eigen::Vector3f ray =
            pinhole ? Eigen::Vector3f((static_cast<float>(x) - cx) * inv_fx, ray_y, 1.0f) : f.rays[row + x];
        per_pixel(ray, d, out);
      }
    }
  });
  std::vector<BlockIndex> all;
  for (const BlockSet& s : local) s.ForEach([&](const BlockIndex& b) { all.push_back(b); });
  return SortedUnique(std::move(all));
}

// Blocks of the axis-aligned bounds of the frustum of pixel rays spanning [rmin, rmax] between
// depths z0 and z1, appended to out (deduplicated through a small direct-mapped cache).
template <typename Cache>
void AppendFrustumSliceBlocks(const FrameContext& c, double inv_bs, const Eigen::Vector3f& rmin,
                              const Eigen::Vector3f& rmax, double z0, double z1, Cache* cache,
                              std::vector<BlockIndex>* out) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int corner = 0; corner < 8; ++corner) {
    const double z = (corner & 4) ? z1 : z0;
    const Eigen::Vector3f p_cam((corner & 1) ? rmax.x() * z : rmin.x() * z, (corner & 2) ? rmax.y() * z : rmin.y() * z,
                                static_cast<float>(z));
    const Eigen::Vector3d p = (c.world_from_cam_R * p_cam + c.world_from_cam_t).cast<double>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const int bx0 = static_cast<int>(std::floor(lo.x() * inv_bs)), bx1 = static_cast<int>(std::floor(hi.x() * inv_bs));
  const int by0 = static_cast<int>(std::floor(lo.y() * inv_bs)), by1 = static_cast<int>(std::floor(hi.y() * inv_bs));
  const int bz0 = static_cast<int>(std::floor(lo.z() * inv_bs)), bz1 = static_cast<int>(std::floor(hi.z() * inv_bs));
  for (int bz = bz0; bz <= bz1; ++bz)
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx) {
        const BlockIndex b{bx, by, bz};
        const size_t slot = BlockIndexHash()(b) % cache->size();
        auto& entry = (*cache)[slot];
        if (entry.first && entry.second == b) continue;
        entry = {true, b};
        out->push_back(b);
      }
}

// Space carving: the blocks of every 8x8 tile's frustum from the minimum depth to the tile's
// farthest depth + truncation, in slices no longer than a block. A conservative superset of the
// blocks every carving ray crosses.
std::vector<BlockIndex> CarvingBlocksByTiles(const FrameContext& c, const TsdfMap& map) {
  const PreparedFrame& f = *c.frame;
  constexpr int kTile = 8;
  const int tiles_x = (f.width + kTile - 1) / kTile, tiles_y = (f.height + kTile - 1) / kTile;
  const double bs = map.block_size();
  const double inv_bs = 1.0 / bs;
  const double trunc = c.truncation;
  tbb::combinable<std::vector<BlockIndex>> local;
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles_y), [&](const tbb::blocked_range<int>& range) {
    auto& out = local.local();
    std::array<std::pair<bool, BlockIndex>, 512> cache{};
    for (int ty = range.begin(); ty < range.end(); ++ty) {
      for (int tx = 0; tx < tiles_x; ++tx) {
        const int x0 = tx * kTile, y0 = ty * kTile;
        const int x1 = std::min(f.width, x0 + kTile), y1 = std::min(f.height, y0 + kTile);
        float zmin = std::numeric_limits<float>::infinity(), zmax = 0.0f;
        // Ray directions spanning the tile (rays at the tile corners bound the pixel rays of a
        // pinhole camera; for distorted cameras the pixel rays themselves are used).
        Eigen::Vector3f rmin = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
        Eigen::Vector3f rmax = -rmin;
        for (int y = y0; y < y1; ++y) {
          const size_t row = static_cast<size_t>(y) * f.width;
          for (int x = x0; x < x1; ++x) {
            const float d = f.depth[row + x];
            if (d <= 0.0f) continue;
            zmin = std::min(zmin, d);
            zmax = std::max(zmax, d);
            const Eigen::Vector3f& r = f.rays[static_cast<size_t>(y) * f.width + x];
            rmin = rmin.cwiseMin(r);
            rmax = rmax.cwiseMax(r);
          }
        }
        if (zmax <= 0.0f) continue;
        double z0 = c.options->space_carving ? c.options->min_depth_m : std::max(1e-3, zmin - trunc);
        const double z_end = zmax + trunc;
        while (z0 < z_end) {
          const double z1 = std::min(z_end, z0 + bs);
          AppendFrustumSliceBlocks(c, inv_bs, rmin, rmax, z0, z1, &cache, &out);
          z0 = z1;
        }
      }
    }
  });
  std::vector<BlockIndex> all;
  local.combine_each([&](const std::vector<BlockIndex>& v) { all.insert(all.end(), v.begin(), v.end()); });
  return SortedUnique(std::move(all));
}

}  // namespace

std::vector<BlockIndex> BandBlocksAlongRays(const FrameContext& c, const TsdfMap& map, int stride) {
  if (c.options->space_carving) return CarvingBlocksByTiles(c, map);
  const float inv_bs = static_cast<float>(1.0 / map.block_size());
  const float trunc = c.truncation;
  const Eigen::Vector3f origin_blocks = c.world_from_cam_t * inv_bs;
  // Band segments (2 truncations long) no longer than a block (with a margin for rounding).
  const bool short_segments = 2.0f * trunc * inv_bs <= 0.999f;
  return CollectOverPixels(c, stride, [&](const Eigen::Vector3f& ray, float d, BlockSet& out) {
    // Band segment origin + q (d -/+ truncation / |ray|), q = the world ray, in block units.
    const Eigen::Vector3f q = c.world_from_cam_R * ray * inv_bs;
    const float s = trunc / ray.norm();
    const Eigen::Vector3f a = origin_blocks + q * (d - s), b = origin_blocks + q * (d + s);
    auto visit = [&](int bx, int by, int bz) { out.Insert({bx, by, bz}); };
    if (short_segments)
      ForEachUnitCellOnShortSegment(a, b, visit);
    else
      ForEachUnitCellOnSegment(a, b, visit);
  });
}

std::vector<BlockIndex> BandBlocksAroundPoints(const FrameContext& c, const TsdfMap& map) {
  if (c.options->space_carving) return CarvingBlocksByTiles(c, map);
  const float inv_bs = static_cast<float>(1.0 / map.block_size());
  const float trunc = c.truncation;
  return CollectOverPixels(c, 1, [&](const Eigen::Vector3f& ray, float d, BlockSet& out) {
    const Eigen::Vector3f p = c.world_from_cam_R * (ray * d) + c.world_from_cam_t;
    const int bx0 = static_cast<int>(std::floor((p.x() - trunc) * inv_bs));
    const int bx1 = static_cast<int>(std::floor((p.x() + trunc) * inv_bs));
    const int by0 = static_cast<int>(std::floor((p.y() - trunc) * inv_bs));
    const int by1 = static_cast<int>(std::floor((p.y() + trunc) * inv_bs));
    const int bz0 = static_cast<int>(std::floor((p.z() - trunc) * inv_bs));
    const int bz1 = static_cast<int>(std::floor((p.z() + trunc) * inv_bs));
    for (int bz = bz0; bz <= bz1; ++bz)
      for (int by = by0; by <= by1; ++by)
        for (int bx = bx0; bx <= bx1; ++bx) out.Insert({bx, by, bz});
  });
}

}  // namespace semslam::mapping::internal
