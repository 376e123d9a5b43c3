#include "semslam/mapping/integrator.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

#include <fmt/format.h>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>
#include "semslam/core/timer.h"

namespace semslam::mapping {

const char* IntegratorTypeName(IntegratorType type) {
  switch (type) {
    case IntegratorType::kSimple:
      return "simple";
    case IntegratorType::kMerged:
      return "merged";
    case IntegratorType::kFast:
      return "fast";
    case IntegratorType::kProjective:
      return "projective";
  }
  return "?";
}

Expected<IntegratorType> ParseIntegratorType(const std::string& name) {
  for (IntegratorType t :
       {IntegratorType::kSimple, IntegratorType::kMerged, IntegratorType::kFast, IntegratorType::kProjective})
    if (name == IntegratorTypeName(t)) return t;
  return InvalidArgument(fmt::format("unknown integrator '{}' (expected simple, merged, fast or projective)", name));
}

const char* WeightingModeName(WeightingMode mode) {
  return mode == WeightingMode::kConstant ? "constant" : "inverse_square_depth";
}

Expected<WeightingMode> ParseWeightingMode(const std::string& name) {
  if (name == "constant") return WeightingMode::kConstant;
  if (name == "inverse_square_depth") return WeightingMode::kInverseSquareDepth;
  return InvalidArgument(fmt::format("unknown weighting '{}' (expected constant or inverse_square_depth)", name));
}

Status IntegratorOptions::Check() const {
  if (!(truncation_m >= 0.0) || !std::isfinite(truncation_m))
    return InvalidArgument(fmt::format("truncation_m must be >= 0 (0: use truncation_voxels), got {}", truncation_m));
  if (truncation_m == 0.0 && !(truncation_voxels > 0.0 && std::isfinite(truncation_voxels)))
    return InvalidArgument(fmt::format("truncation_voxels must be > 0, got {}", truncation_voxels));
  if (!(min_depth_m >= 0.0) || !(max_depth_m > min_depth_m) || !std::isfinite(max_depth_m))
    return InvalidArgument(
        fmt::format("depth range must satisfy 0 <= min_depth_m < max_depth_m, got [{}, {}]", min_depth_m, max_depth_m));
  if (!(max_weight > 0.0f)) return InvalidArgument(fmt::format("max_weight must be > 0, got {}", max_weight));
  if (num_threads < 0) return InvalidArgument(fmt::format("num_threads must be >= 0, got {}", num_threads));
  if (!(start_voxel_subsampling >= 1.0))
    return InvalidArgument(fmt::format("start_voxel_subsampling must be >= 1, got {}", start_voxel_subsampling));
  if (max_consecutive_ray_collisions < 0)
    return InvalidArgument(
        fmt::format("max_consecutive_ray_collisions must be >= 0, got {}", max_consecutive_ray_collisions));
  return Status::Ok();
}

namespace {

constexpr int kNumLocks = 4096;

// Approximate concurrent set of 64-bit keys (Voxblox's ApproxHashSet idea): a slot holds the
// last key hashed to it; Insert returns false when the slot already held this key.
class ApproxKeySet {
 public:
  explicit ApproxKeySet(int log2_size) : mask_((size_t{1} << log2_size) - 1), slots_(mask_ + 1) { Clear(); }
  void Clear() {
    for (auto& s : slots_) s.store(kEmpty, std::memory_order_relaxed);
  }
  bool Insert(uint64_t key) {
    const size_t slot = Mix(key) & mask_;
    return slots_[slot].exchange(key, std::memory_order_relaxed) != key;
  }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  static uint64_t Mix(uint64_t x) {
    x ^= x >> 31;
    x *= 0x7fb5d329728ea185ULL;
    x ^= x >> 27;
    x *= 0x81dadef4bc2dd44dULL;
    return x ^ (x >> 33);
  }
  size_t mask_;
  std::vector<std::atomic<uint64_t>> slots_;
};

uint64_t PackKey(int x, int y, int z) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(x) & 0x1FFFFF) << 42) |
         (static_cast<uint64_t>(static_cast<uint32_t>(y) & 0x1FFFFF) << 21) |
         (static_cast<uint64_t>(static_cast<uint32_t>(z) & 0x1FFFFF));
}

// Visits every cell of a grid with cell size h that the segment a -> b passes through, in order
// (Amanatides & Woo). visit(ix, iy, iz) returns false to stop.
template <typename Visit>
void TraverseGrid(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double h, Visit&& visit) {
  const double inv_h = 1.0 / h;
  int idx[3], end[3], step[3];
  double t_max[3], t_delta[3];
  const Eigen::Vector3d d = b - a;
  int steps_left = 1;
  for (int i = 0; i < 3; ++i) {
    idx[i] = static_cast<int>(std::floor(a[i] * inv_h));
    end[i] = static_cast<int>(std::floor(b[i] * inv_h));
    steps_left += std::abs(end[i] - idx[i]);
    if (d[i] > 0) {
      step[i] = 1;
      t_delta[i] = h / d[i];
      t_max[i] = ((idx[i] + 1) * h - a[i]) / d[i];
    } else if (d[i] < 0) {
      step[i] = -1;
      t_delta[i] = -h / d[i];
      t_max[i] = (idx[i] * h - a[i]) / d[i];
    } else {
      step[i] = 0;
      t_delta[i] = std::numeric_limits<double>::infinity();
      t_max[i] = std::numeric_limits<double>::infinity();
    }
  }
  while (steps_left-- > 0) {
    if (!visit(idx[0], idx[1], idx[2])) return;
    const int axis = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    if (t_max[axis] > 1.0) return;
    idx[axis] += step[axis];
    t_max[axis] += t_delta[axis];
  }
}

struct PreparedFrame {
  int width = 0, height = 0;
  std::vector<float> depth;           // valid depth (m) or 0
  bool color_same_size = false;       // colour pixel index == depth pixel index
  std::vector<Eigen::Vector3f> rays;  // per pixel, z = 1, camera frame
  std::vector<float> ray_norm;        // |ray|
  std::vector<int> color_index;       // pixel -> colour pixel index, or -1
  const FrameInput* input = nullptr;
  bool semantic = false;
  size_t valid = 0, skipped = 0;
};

}  // namespace

struct TsdfIntegrator::Impl {
  std::vector<std::mutex> locks = std::vector<std::mutex>(kNumLocks);
  // Ray cache for the last camera.
  Camera ray_camera;
  std::vector<Eigen::Vector3f> rays;
  std::vector<float> ray_norm;
  std::vector<float> depth;  // buffer reused across frames
  int color_w = 0, color_h = 0;
  std::vector<int> color_index;
  std::unique_ptr<ApproxKeySet> start_set;
  std::unique_ptr<ApproxKeySet> observed_set;
};

TsdfIntegrator::TsdfIntegrator(IntegratorOptions options, SemanticOptions semantic)
    : options_(std::move(options)), semantic_(semantic), impl_(std::make_unique<Impl>()) {}
TsdfIntegrator::~TsdfIntegrator() = default;

namespace {

bool SameCamera(const Camera& a, const Camera& b) {
  return a.model == b.model && a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.distortion == b.distortion;
}

struct Context {
  const IntegratorOptions* options;
  const SemanticOptions* semantic;
  const PreparedFrame* frame;
  float voxel_size;
  float truncation;
  float max_weight;
  Eigen::Matrix3f cam_from_world_R;
  Eigen::Vector3f cam_from_world_t;
  Eigen::Matrix3f world_from_cam_R;
  Eigen::Vector3f world_from_cam_t;
};

inline float MeasurementWeight(const Context& c, float z, float sdf) {
  float w = c.options->weighting == WeightingMode::kConstant ? 1.0f : 1.0f / (z * z);
  if (c.options->weight_dropoff && sdf < -c.voxel_size && c.truncation > c.voxel_size)
    w *= std::max(0.0f, (c.truncation + sdf) / (c.truncation - c.voxel_size));
  return w;
}

// Fuses the semantic measurement of pixel `pixel` into one voxel.
inline void FuseSemantics(const Context& c, int pixel, SemanticVoxel* sv) {
  const FrameInput& in = *c.frame->input;
  if (in.distributions != nullptr) {
    const auto* d = in.distributions->entries.data() + static_cast<size_t>(pixel) * in.distributions->k;
    FuseDistribution(*c.semantic, d, in.distributions->k, sv);
  } else if (in.labels != nullptr) {
    const uint16_t label = in.labels->data()[pixel];
    if (!(label == 0 && c.semantic->ignore_label_zero)) {
      const float p = in.confidence != nullptr ? in.confidence->data()[pixel] : c.semantic->measurement_probability;
      FuseLabel(*c.semantic, label, p, sv);
    }
  }
  if (in.instances != nullptr) FuseInstance(in.instances->data()[pixel], sv);
}

// Updates one voxel with signed distance sdf (already >= -truncation) of weight w seen by
// `pixel`. Returns true when the voxel was inside the band (|sdf| < truncation).
inline bool UpdateVoxel(const Context& c, float sdf, float w, int pixel, TsdfVoxel* v, SemanticVoxel* sv) {
  if (w <= 0.0f) return false;
  const float d = std::min(sdf, c.truncation);
  const float new_weight = v->weight + w;
  v->distance = (v->distance * v->weight + d * w) / new_weight;
  v->weight = std::min(new_weight, c.max_weight);
  const bool in_band = sdf < c.truncation;
  if (!in_band) return false;
  const PreparedFrame& f = *c.frame;
  if (!f.color_index.empty()) {
    const int ci = f.color_index[pixel];
    if (ci >= 0) {
      const uint8_t* rgb = f.input->color->data() + static_cast<size_t>(ci) * 3;
      const float cw = v->color_weight + w;
      const float inv = 1.0f / cw;
      const float a = v->color_weight * inv, b = w * inv;
      // a + b = 1, so the blend of two values in [0, 255] stays in [0, 255.5).
      v->rgb[0] = static_cast<uint8_t>(a * v->rgb[0] + b * rgb[0] + 0.5f);
      v->rgb[1] = static_cast<uint8_t>(a * v->rgb[1] + b * rgb[1] + 0.5f);
      v->rgb[2] = static_cast<uint8_t>(a * v->rgb[2] + b * rgb[2] + 0.5f);
      v->color_weight = std::min(cw, c.max_weight);
    }
  }
  if (sv != nullptr && f.semantic) FuseSemantics(c, pixel, sv);
  return true;
}

// Blocks the truncation band (or, with carving, the whole ray) of the frame touches: the depth
// image is cut into tiles; the frustum of each tile between (min depth - truncation) and
// (max depth + truncation), in slices no longer than a block, contributes the blocks of its
// axis-aligned bounds. A conservative superset of the blocks every band segment crosses.
std::vector<BlockIndex> TouchedBlocksByTiles(const Context& c, const TsdfMap& map);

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

// Visits every block the segment a -> b (in block units: world / block size) crosses, in order
// (Amanatides & Woo on the block grid; exactly the cells between floor(a) and floor(b)).
template <typename Visit>
inline void WalkBlocks(const Eigen::Vector3f& a, const Eigen::Vector3f& b, Visit&& visit) {
  int idx[3], end[3], step[3];
  float t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    idx[i] = static_cast<int>(std::floor(a[i]));
    end[i] = static_cast<int>(std::floor(b[i]));
    const float d = b[i] - a[i];
    if (idx[i] == end[i]) {
      step[i] = 0;
      t_delta[i] = 0.0f;
      t_max[i] = std::numeric_limits<float>::infinity();
    } else if (d > 0.0f) {
      step[i] = 1;
      t_delta[i] = 1.0f / d;
      t_max[i] = (static_cast<float>(idx[i] + 1) - a[i]) / d;
    } else {
      step[i] = -1;
      t_delta[i] = -1.0f / d;
      t_max[i] = (a[i] - static_cast<float>(idx[i])) / -d;
    }
  }
  visit(idx[0], idx[1], idx[2]);
  while (idx[0] != end[0] || idx[1] != end[1] || idx[2] != end[2]) {
    // Axes that reached their end cell have t_max = inf, so the minimum is an axis still to step.
    const int axis = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    idx[axis] += step[axis];
    t_max[axis] = idx[axis] == end[axis] ? std::numeric_limits<float>::infinity() : t_max[axis] + t_delta[axis];
    visit(idx[0], idx[1], idx[2]);
  }
}

// WalkBlocks for a segment no longer than one block along every axis (floor(a) and floor(b) differ
// by at most 1 per axis): the blocks are floor(a) and one more per boundary crossed, in the order
// of the crossings, found without divisions (t_i = num_i / den_i compared by cross-multiplying).
template <typename Visit>
inline void WalkShortSegment(const Eigen::Vector3f& a, const Eigen::Vector3f& b, Visit&& visit) {
  int idx[3], step[3];
  float num[3], den[3];
  int axes[3], n = 0;
  for (int i = 0; i < 3; ++i) {
    const float fa = std::floor(a[i]);
    idx[i] = static_cast<int>(fa);
    step[i] = static_cast<int>(std::floor(b[i])) - idx[i];  // -1, 0 or 1
    if (step[i] == 0) continue;
    den[i] = std::abs(b[i] - a[i]);
    num[i] = step[i] > 0 ? (fa + 1.0f - a[i]) : (a[i] - fa);
    axes[n++] = i;
  }
  // Crossed axes in the order of their crossing times (at most 3: insertion sort).
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && num[axes[j]] * den[axes[j - 1]] < num[axes[j - 1]] * den[axes[j]]; --j)
      std::swap(axes[j], axes[j - 1]);
  visit(idx[0], idx[1], idx[2]);
  for (int i = 0; i < n; ++i) {
    idx[axes[i]] += step[axes[i]];
    visit(idx[0], idx[1], idx[2]);
  }
}

// Without carving, from the points of every `stride`-th pixel in both directions. The
// projective integrator takes every block its band segments (point -/+ truncation along the
// ray) cross, walked exactly on the block grid (like Open3D's stride-4 allocation it may miss a
// block that only skipped pixels reach); the ray casters take the blocks within a cube of
// half-size truncation around every point (stride 1), which holds every voxel their rays visit.
std::vector<BlockIndex> TouchedBlocks(const Context& c, const TsdfMap& map, int stride) {
  if (c.options->space_carving) return TouchedBlocksByTiles(c, map);
  const PreparedFrame& f = *c.frame;
  const float inv_bs = static_cast<float>(1.0 / map.block_size());
  const float trunc = c.truncation;
  const bool along_ray = c.options->type == IntegratorType::kProjective;
  // Pinhole rays are computed (no read of the strided ray table: cache misses); others looked up.
  const Camera& cam = f.input->camera;
  const bool pinhole = !cam.HasDistortion();
  const float inv_fx = static_cast<float>(1.0 / cam.fx), inv_fy = static_cast<float>(1.0 / cam.fy);
  const float cx = static_cast<float>(cam.cx), cy = static_cast<float>(cam.cy);
  const Eigen::Vector3f origin_blocks = c.world_from_cam_t * inv_bs;
  // Band segments (2 truncations long) no longer than a block (with a margin for rounding).
  const bool short_segments = 2.0f * trunc * inv_bs <= 0.999f;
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
        if (along_ray) {
          // Band segment origin + q (d -/+ truncation / |ray|), q = the world ray, in block units.
          const Eigen::Vector3f q = c.world_from_cam_R * ray * inv_bs;
          const float s = trunc / ray.norm();
          const Eigen::Vector3f a = origin_blocks + q * (d - s), b = origin_blocks + q * (d + s);
          auto visit = [&](int bx, int by, int bz) { out.Insert({bx, by, bz}); };
          if (short_segments)
            WalkShortSegment(a, b, visit);
          else
            WalkBlocks(a, b, visit);
          continue;
        }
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
      }
    }
  });
  std::vector<BlockIndex> all;
  for (const BlockSet& s : local) s.ForEach([&](const BlockIndex& b) { all.push_back(b); });
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

std::vector<BlockIndex> TouchedBlocksByTiles(const Context& c, const TsdfMap& map) {
  const PreparedFrame& f = *c.frame;
  constexpr int kTile = 8;
  const int tiles_x = (f.width + kTile - 1) / kTile, tiles_y = (f.height + kTile - 1) / kTile;
  const double bs = map.block_size();
  const double inv_bs = 1.0 / bs;
  const double trunc = c.truncation;
  tbb::combinable<std::vector<BlockIndex>> local;
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles_y), [&](const tbb::blocked_range<int>& range) {
    auto& out = local.local();
    constexpr int kCache = 512;
    std::array<BlockIndex, kCache> cache;
    std::array<bool, kCache> cache_used{};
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
          Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
          Eigen::Vector3d hi = -lo;
          for (int corner = 0; corner < 8; ++corner) {
            const double z = (corner & 4) ? z1 : z0;
            const Eigen::Vector3f p_cam((corner & 1) ? rmax.x() * z : rmin.x() * z,
                                        (corner & 2) ? rmax.y() * z : rmin.y() * z, static_cast<float>(z));
            const Eigen::Vector3d p = (c.world_from_cam_R * p_cam + c.world_from_cam_t).cast<double>();
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
          }
          const int bx0 = static_cast<int>(std::floor(lo.x() * inv_bs)),
                    bx1 = static_cast<int>(std::floor(hi.x() * inv_bs));
          const int by0 = static_cast<int>(std::floor(lo.y() * inv_bs)),
                    by1 = static_cast<int>(std::floor(hi.y() * inv_bs));
          const int bz0 = static_cast<int>(std::floor(lo.z() * inv_bs)),
                    bz1 = static_cast<int>(std::floor(hi.z() * inv_bs));
          for (int bz = bz0; bz <= bz1; ++bz)
            for (int by = by0; by <= by1; ++by)
              for (int bx = bx0; bx <= bx1; ++bx) {
                const BlockIndex b{bx, by, bz};
                const size_t slot = BlockIndexHash()(b) % kCache;
                if (cache_used[slot] && cache[slot] == b) continue;
                cache_used[slot] = true;
                cache[slot] = b;
                out.push_back(b);
              }
          z0 = z1;
        }
      }
    }
  });
  std::vector<BlockIndex> all;
  local.combine_each([&](const std::vector<BlockIndex>& v) { all.insert(all.end(), v.begin(), v.end()); });
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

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

// Per-frame constants of the projective voxel update and the update of one voxel by one pixel.
struct ProjectiveKernel {
  const Context* c = nullptr;
  float fx = 0, fy = 0, cx = 0, cy = 0;
  float min_z = 0, max_u = 0, max_v = 0;
  float vs = 0, trunc = 0, max_weight = 0, dropoff_scale = 0;
  int w = 0;
  bool constant_weight = true, dropoff = false;
  float inv_fx = 0, inv_fy = 0;
  const float* depth = nullptr;      // valid depth per pixel (0 = none)
  const float* ray_norm = nullptr;   // |ray| per pixel (the scalar loop; AVX2 computes it)
  const int* color_index = nullptr;  // null: colour pixel = depth pixel
  const uint8_t* color = nullptr;    // null: no colour

  // Fuses signed distance sdf (>= -trunc) with weight > 0 seen by `pixel` into vox; returns true
  // when the voxel lies inside the band.
  inline bool Apply(TsdfVoxel& vox, float sdf, float weight, int pixel, SemanticVoxel* sv) const {
    const float dist = std::min(sdf, trunc);
    const float new_weight = vox.weight + weight;
    vox.distance = (vox.distance * vox.weight + dist * weight) / new_weight;
    vox.weight = std::min(new_weight, max_weight);
    if (sdf >= trunc) return false;
    if (color != nullptr) {
      const int ci = color_index != nullptr ? color_index[pixel] : pixel;
      if (ci >= 0) {
        const uint8_t* rgb = color + static_cast<size_t>(ci) * 3;
        const float cw = vox.color_weight + weight;
        const float inv = 1.0f / cw;
        const float a = vox.color_weight * inv, b = weight * inv;
        // a + b = 1, so the blend of two values in [0, 255] stays in [0, 255.5).
        vox.rgb[0] = static_cast<uint8_t>(a * vox.rgb[0] + b * rgb[0] + 0.5f);
        vox.rgb[1] = static_cast<uint8_t>(a * vox.rgb[1] + b * rgb[1] + 0.5f);
        vox.rgb[2] = static_cast<uint8_t>(a * vox.rgb[2] + b * rgb[2] + 0.5f);
        vox.color_weight = std::min(cw, max_weight);
      }
    }
    if (sv != nullptr) FuseSemantics(*c, pixel, sv);
    return true;
  }
};

struct BlockUpdateResult {
  size_t updates = 0;
  bool any_update = false, any_band = false;
};

// Scalar projective update of one block whose voxel (0, 0, 0) centre is `base` in the camera
// frame; step_* are one voxel along the world axes, in the camera frame.
BlockUpdateResult UpdateBlockScalar(const ProjectiveKernel& k, const Camera& cam, bool distorted,
                                    const Eigen::Vector3f& base, const Eigen::Vector3f& step_x,
                                    const Eigen::Vector3f& step_y, const Eigen::Vector3f& step_z, TsdfVoxel* voxels,
                                    SemanticVoxel* sem) {
  BlockUpdateResult r;
  for (int z = 0; z < kBlockSize; ++z) {
    for (int y = 0; y < kBlockSize; ++y) {
      const Eigen::Vector3f row = base + step_z * static_cast<float>(z) + step_y * static_cast<float>(y);
      const int row_offset = LinearVoxelIndex(0, y, z);
      for (int x = 0; x < kBlockSize; ++x) {
        const Eigen::Vector3f p = row + step_x * static_cast<float>(x);
        const float pz = p.z();
        if (pz <= k.min_z) continue;
        int ui, vi;
        if (!distorted) {
          const float inv_z = 1.0f / pz;
          const float u = k.fx * p.x() * inv_z + k.cx, v = k.fy * p.y() * inv_z + k.cy;
          if (!(u > -0.5f && v > -0.5f && u < k.max_u && v < k.max_v)) continue;
          ui = static_cast<int>(u + 0.5f);
          vi = static_cast<int>(v + 0.5f);
        } else {
          const auto uv = cam.Project(p.cast<double>());
          if (!uv) continue;
          if (!((*uv).x() > -0.5 && (*uv).y() > -0.5 && (*uv).x() < k.max_u && (*uv).y() < k.max_v)) continue;
          ui = static_cast<int>((*uv).x() + 0.5);
          vi = static_cast<int>((*uv).y() + 0.5);
        }
        const int pixel = vi * k.w + ui;
        const float d = k.depth[pixel];
        if (d <= 0.0f) continue;
        const float sdf = (d - pz) * k.ray_norm[pixel];
        if (sdf < -k.trunc) continue;
        float weight = k.constant_weight ? 1.0f : 1.0f / (d * d);
        if (k.dropoff && sdf < -k.vs) weight *= (k.trunc + sdf) * k.dropoff_scale;
        if (!(weight > 0.0f)) continue;
        r.any_band |=
            k.Apply(voxels[row_offset + x], sdf, weight, pixel, sem != nullptr ? sem + row_offset + x : nullptr);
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
// (gathers) and the band test in AVX2; the voxels that receive a measurement are then updated one
// by one with the scalar Apply. Pinhole cameras only.
static_assert(kBlockSize == 8, "the AVX2 kernel processes one 8-voxel row per register");
__attribute__((target("avx2,fma"))) BlockUpdateResult UpdateBlockAvx2(
    const ProjectiveKernel& k, const Eigen::Vector3f& base, const Eigen::Vector3f& step_x,
    const Eigen::Vector3f& step_y, const Eigen::Vector3f& step_z, TsdfVoxel* voxels, SemanticVoxel* sem) {
  BlockUpdateResult r;
  const __m256 iota = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 x0 = _mm256_fmadd_ps(iota, _mm256_set1_ps(step_x.x()), _mm256_set1_ps(base.x()));
  const __m256 y0 = _mm256_fmadd_ps(iota, _mm256_set1_ps(step_x.y()), _mm256_set1_ps(base.y()));
  const __m256 z0 = _mm256_fmadd_ps(iota, _mm256_set1_ps(step_x.z()), _mm256_set1_ps(base.z()));
  const __m256 min_z = _mm256_set1_ps(k.min_z), one = _mm256_set1_ps(1.0f), half = _mm256_set1_ps(0.5f);
  const __m256 neg_half = _mm256_set1_ps(-0.5f), max_u = _mm256_set1_ps(k.max_u), max_v = _mm256_set1_ps(k.max_v);
  const __m256 fx = _mm256_set1_ps(k.fx), fy = _mm256_set1_ps(k.fy), cx = _mm256_set1_ps(k.cx),
               cy = _mm256_set1_ps(k.cy);
  const __m256 neg_trunc = _mm256_set1_ps(-k.trunc), trunc = _mm256_set1_ps(k.trunc), zero = _mm256_setzero_ps();
  const __m256 neg_vs = _mm256_set1_ps(-k.vs), dropoff_scale = _mm256_set1_ps(k.dropoff_scale);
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
      __m256 weight = k.constant_weight ? one : _mm256_div_ps(one, _mm256_mul_ps(d, d));
      if (k.dropoff) {
        const __m256 behind = _mm256_cmp_ps(sdf, neg_vs, _CMP_LT_OQ);
        const __m256 scaled = _mm256_mul_ps(weight, _mm256_mul_ps(_mm256_add_ps(trunc, sdf), dropoff_scale));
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
        r.any_band |= k.Apply(voxels[row_offset + x], sdf_lane[x], weight_lane[x], pixel_lane[x],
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

// Projective update of every voxel of the given blocks. blocks[i] may be null for a block the map
// does not have yet: it is then fused into a scratch block, and only when a voxel lands inside the
// band is it kept (created[i]), so that blocks the band does not reach cost no allocation. Returns
// voxel updates; sets in_band[i] when block i has a voxel inside the band.
size_t ProjectiveUpdate(const Context& c, const std::vector<BlockIndex>& indices, std::vector<Block*>& blocks,
                        bool semantic, std::vector<std::unique_ptr<Block>>* created, std::vector<uint8_t>* in_band) {
  const PreparedFrame& f = *c.frame;
  const Camera& cam = f.input->camera;
  const bool distorted = cam.HasDistortion();
  ProjectiveKernel k;
  k.c = &c;
  k.fx = static_cast<float>(cam.fx);
  k.fy = static_cast<float>(cam.fy);
  k.cx = static_cast<float>(cam.cx);
  k.cy = static_cast<float>(cam.cy);
  k.min_z = static_cast<float>(c.options->min_depth_m) * 0.5f;
  k.w = f.width;
  k.max_u = f.width - 0.5f;
  k.max_v = f.height - 0.5f;
  k.vs = c.voxel_size;
  k.trunc = c.truncation;
  k.max_weight = c.max_weight;
  k.constant_weight = c.options->weighting == WeightingMode::kConstant;
  k.dropoff = c.options->weight_dropoff && k.trunc > k.vs;
  k.dropoff_scale = k.dropoff ? 1.0f / (k.trunc - k.vs) : 0.0f;
  k.inv_fx = static_cast<float>(1.0 / cam.fx);
  k.inv_fy = static_cast<float>(1.0 / cam.fy);
  k.depth = f.depth.data();
  k.ray_norm = f.ray_norm.data();
  k.color_index = f.color_index.empty() || f.color_same_size ? nullptr : f.color_index.data();
  k.color = !f.color_index.empty() ? f.input->color->data() : nullptr;
#ifdef SEMSLAM_MAPPING_AVX2
  const bool simd = !distorted && c.options->use_simd && CpuHasAvx2();
#endif
  const Eigen::Matrix3f R = c.cam_from_world_R;
  const Eigen::Vector3f t = c.cam_from_world_t;
  const Eigen::Vector3f step_x = R.col(0) * k.vs;
  const Eigen::Vector3f step_y = R.col(1) * k.vs;
  const Eigen::Vector3f step_z = R.col(2) * k.vs;
  in_band->assign(blocks.size(), 0);
  created->resize(blocks.size());
  // Blocks are visited in the image order of their centres' projections (16-pixel tiles, row by
  // row), so that consecutive blocks read neighbouring depth and colour pixels (cache hits).
  std::vector<std::pair<uint64_t, uint32_t>> order(blocks.size());
  const float half_block = 0.5f * (kBlockSize - 1);
  const Eigen::Vector3f centre_offset = (step_x + step_y + step_z) * half_block;
  for (size_t i = 0; i < blocks.size(); ++i) {
    const BlockIndex& b = indices[i];
    const Eigen::Vector3f p = R * Eigen::Vector3f((b.x * kBlockSize + 0.5f) * k.vs, (b.y * kBlockSize + 0.5f) * k.vs,
                                                  (b.z * kBlockSize + 0.5f) * k.vs) +
                              t + centre_offset;
    uint64_t key = ~uint64_t{0} >> 32;
    if (p.z() > 1e-6f) {
      const float u = std::clamp(k.fx * p.x() / p.z() + k.cx, 0.0f, k.max_u);
      const float v = std::clamp(k.fy * p.y() / p.z() + k.cy, 0.0f, k.max_v);
      key = static_cast<uint64_t>(static_cast<int>(v) / 16) * 4096 + static_cast<uint64_t>(static_cast<int>(u) / 16);
    }
    order[i] = {key, static_cast<uint32_t>(i)};
  }
  std::sort(order.begin(), order.end());
  tbb::combinable<size_t> updates([] { return size_t{0}; });
  tbb::enumerable_thread_specific<std::unique_ptr<Block>> scratch;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks.size(), 4), [&](const tbb::blocked_range<size_t>& range) {
    size_t& count = updates.local();
    for (size_t oi = range.begin(); oi < range.end(); ++oi) {
      const size_t bi = order[oi].second;
      Block* target = blocks[bi];
      if (target == nullptr) {
        auto& s = scratch.local();
        if (!s) s = std::make_unique<Block>();
        std::fill(s->voxels.begin(), s->voxels.end(), TsdfVoxel{});
        if (semantic) {
          s->EnsureSemantic();
          std::fill(s->semantic->begin(), s->semantic->end(), SemanticVoxel{});
        }
        s->index = indices[bi];
        s->updated = false;
        target = s.get();
      }
      Block& block = *target;
      const BlockIndex& index = indices[bi];
      const Eigen::Vector3f origin((index.x * kBlockSize + 0.5f) * k.vs, (index.y * kBlockSize + 0.5f) * k.vs,
                                   (index.z * kBlockSize + 0.5f) * k.vs);
      const Eigen::Vector3f base = R * origin + t;
      TsdfVoxel* const voxels = block.voxels.data();
      SemanticVoxel* const sem = (semantic && f.semantic && block.semantic) ? block.semantic->data() : nullptr;
      BlockUpdateResult r;
#ifdef SEMSLAM_MAPPING_AVX2
      if (simd)
        r = UpdateBlockAvx2(k, base, step_x, step_y, step_z, voxels, sem);
      else
#endif
        r = UpdateBlockScalar(k, cam, distorted, base, step_x, step_y, step_z, voxels, sem);
      count += r.updates;
      if (r.any_update) block.updated = true;
      (*in_band)[bi] = r.any_band ? 1 : 0;
      if (blocks[bi] == nullptr && (r.any_band || (r.any_update && c.options->space_carving))) {
        auto kept = std::make_unique<Block>();
        kept->index = index;
        kept->voxels = block.voxels;
        if (semantic) {
          kept->EnsureSemantic();
          *kept->semantic = *block.semantic;
        }
        kept->updated = true;
        (*created)[bi] = std::move(kept);
      }
    }
  });
  return updates.combine(std::plus<size_t>());
}

// One ray of a ray-casting integrator: world point, pixel it came from (attributes), weight
// scale (bundled rays weigh the sum of their pixels).
struct Ray {
  Eigen::Vector3f point;
  int pixel;
  float depth;
  float weight;  // measurement weight (before drop-off)
};

struct RayCaster {
  const Context& c;
  const TsdfMap& map;
  std::vector<std::mutex>& locks;
  ApproxKeySet* observed = nullptr;  // fast integrator
  int max_collisions = 0;

  // Casts one ray; returns voxel updates.
  size_t Cast(const Ray& ray) const {
    const Eigen::Vector3f origin = c.world_from_cam_t;
    Eigen::Vector3f dir = ray.point - origin;
    const float len = dir.norm();
    if (len <= 0.0f) return 0;
    dir /= len;
    const float trunc = c.truncation;
    const Eigen::Vector3f end = ray.point + dir * trunc;
    Eigen::Vector3f start;
    if (c.options->space_carving) {
      const float ray_scale = len / ray.depth;  // |ray| of the pixel
      start = origin + dir * static_cast<float>(c.options->min_depth_m) * ray_scale;
    } else {
      start = ray.point - dir * std::min(trunc, len);
    }
    const double vs = c.voxel_size;
    // The fast integrator casts from behind the surface towards the camera so that the part it
    // may cut short is free space.
    const bool reverse = observed != nullptr;
    const Eigen::Vector3d a = (reverse ? end : start).cast<double>();
    const Eigen::Vector3d b = (reverse ? start : end).cast<double>();
    size_t updates = 0;
    int collisions = 0;
    Block* block = nullptr;
    BlockIndex block_index{std::numeric_limits<int>::min(), 0, 0};
    std::mutex* held = nullptr;
    TraverseGrid(a, b, vs, [&](int ix, int iy, int iz) {
      if (observed != nullptr) {
        if (!observed->Insert(PackKey(ix, iy, iz))) {
          if (++collisions > max_collisions) return false;
        } else {
          collisions = 0;
        }
      }
      const BlockIndex bi{FloorDiv(ix, kBlockSize), FloorDiv(iy, kBlockSize), FloorDiv(iz, kBlockSize)};
      if (bi != block_index) {
        if (held != nullptr) held->unlock();
        held = nullptr;
        block_index = bi;
        block = const_cast<Block*>(map.FindBlock(bi));
        if (block == nullptr) return true;  // outside the allocated set (cannot happen for band voxels)
        held = &locks[BlockIndexHash()(bi) % kNumLocks];
        held->lock();
      }
      if (block == nullptr) return true;
      const Eigen::Vector3f center((ix + 0.5f) * c.voxel_size, (iy + 0.5f) * c.voxel_size, (iz + 0.5f) * c.voxel_size);
      const float sdf = (ray.point - center).dot(dir);
      if (sdf < -trunc) return true;
      float w = ray.weight;
      if (c.options->weight_dropoff && sdf < -c.voxel_size && trunc > c.voxel_size)
        w *= std::max(0.0f, (trunc + sdf) / (trunc - c.voxel_size));
      const int lin = LinearVoxelIndex(ix - bi.x * kBlockSize, iy - bi.y * kBlockSize, iz - bi.z * kBlockSize);
      SemanticVoxel* sv = block->semantic ? &(*block->semantic)[lin] : nullptr;
      if (w > 0.0f) {
        UpdateVoxel(c, sdf, w, ray.pixel, &block->voxels[lin], sv);
        block->updated = true;
        ++updates;
      }
      return true;
    });
    if (held != nullptr) held->unlock();
    return updates;
  }
};

float BaseWeight(const IntegratorOptions& o, float z) {
  return o.weighting == WeightingMode::kConstant ? 1.0f : 1.0f / (z * z);
}

}  // namespace

Expected<IntegrationStats> TsdfIntegrator::Integrate(const FrameInput& in, TsdfMap* map) {
  SEMSLAM_RETURN_IF_ERROR(options_.Check());
  if (map == nullptr) return InvalidArgument("Integrate: map is null");
  if (!(map->voxel_size() > 0.0) || !std::isfinite(map->voxel_size()))
    return InvalidArgument(fmt::format("voxel size must be > 0, got {}", map->voxel_size()));
  if (in.depth == nullptr || in.depth->empty()) return InvalidArgument("Integrate: the frame has no depth image");
  const DepthImage& depth = *in.depth;
  if (depth.channels() != 1) return InvalidArgument("Integrate: depth image must have one channel");
  SEMSLAM_RETURN_IF_ERROR(in.camera.Check());
  if (in.camera.width != depth.width() || in.camera.height != depth.height())
    return InvalidArgument(fmt::format("Integrate: camera is {}x{} but the depth image is {}x{}", in.camera.width,
                                       in.camera.height, depth.width(), depth.height()));
  auto same_size = [&](const auto* img, const char* what) -> Status {
    if (img != nullptr && (img->width() != depth.width() || img->height() != depth.height()))
      return InvalidArgument(fmt::format("Integrate: {} image is {}x{} but the depth image is {}x{}", what,
                                         img->width(), img->height(), depth.width(), depth.height()));
    return Status::Ok();
  };
  SEMSLAM_RETURN_IF_ERROR(same_size(in.labels, "label"));
  SEMSLAM_RETURN_IF_ERROR(same_size(in.confidence, "confidence"));
  SEMSLAM_RETURN_IF_ERROR(same_size(in.instances, "instance"));
  if (in.distributions != nullptr && !in.distributions->empty() &&
      (in.distributions->width != depth.width() || in.distributions->height != depth.height() ||
       in.distributions->k <= 0 ||
       in.distributions->entries.size() != static_cast<size_t>(depth.width()) * depth.height() * in.distributions->k))
    return InvalidArgument("Integrate: label distribution image does not match the depth image");
  if (in.color != nullptr && !in.color->empty() && in.color->channels() != 3)
    return InvalidArgument("Integrate: colour image must have 3 channels");
  if (!options_.skip_classes.empty() && in.labels == nullptr)
    return InvalidArgument("Integrate: skip_classes needs a label image");
  const bool semantic =
      in.labels != nullptr || (in.distributions != nullptr && !in.distributions->empty()) || in.instances != nullptr;
  if (semantic) {
    SEMSLAM_RETURN_IF_ERROR(semantic_.Check());
    if (map->semantic_num_classes() == 0) map->set_semantic_num_classes(semantic_.num_classes);
    if (map->semantic_num_classes() != semantic_.num_classes)
      return InvalidArgument(fmt::format("Integrate: the map's semantic layer has {} classes, the options {}",
                                         map->semantic_num_classes(), semantic_.num_classes));
  }
  const double truncation = options_.TruncationMetres(map->voxel_size());
  if (map->truncation_m() == 0.0) map->set_truncation_m(truncation);

  // Prepare per-pixel data.
  Stopwatch stage_watch;
  PreparedFrame f;
  f.width = depth.width();
  f.height = depth.height();
  f.input = &in;
  f.semantic = semantic;
  if (!SameCamera(impl_->ray_camera, in.camera) || impl_->rays.size() != depth.num_pixels()) {
    impl_->ray_camera = in.camera;
    impl_->rays.resize(depth.num_pixels());
    impl_->ray_norm.resize(depth.num_pixels());
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) {
        const auto r = in.camera.Unproject(Eigen::Vector2d(x, y));
        const Eigen::Vector3f rf = r ? r->cast<float>() : Eigen::Vector3f(0, 0, 1);
        impl_->rays[static_cast<size_t>(y) * f.width + x] = rf;
        impl_->ray_norm[static_cast<size_t>(y) * f.width + x] = rf.norm();
      }
  }
  f.rays.swap(impl_->rays);
  f.ray_norm.swap(impl_->ray_norm);
  struct RestoreRays {
    Impl* impl;
    PreparedFrame* f;
    ~RestoreRays() {
      impl->rays.swap(f->rays);
      impl->ray_norm.swap(f->ray_norm);
      impl->depth.swap(f->depth);
      if (!f->color_index.empty()) impl->color_index.swap(f->color_index);
    }
  } restore{impl_.get(), &f};

  // Valid depths (0 outside the range, NaN, skipped classes).
  f.depth.swap(impl_->depth);
  f.depth.resize(depth.num_pixels());
  float* const out_depth = f.depth.data();
  const float min_d = static_cast<float>(options_.min_depth_m), max_d = static_cast<float>(options_.max_depth_m);
  const float* const raw = depth.data();
  if (options_.skip_classes.empty() || in.labels == nullptr) {
    size_t valid = 0;
    for (size_t i = 0; i < depth.num_pixels(); ++i) {
      const float d = raw[i];
      const bool ok = d >= min_d && d <= max_d;  // false for NaN
      valid += ok ? 1 : 0;
      out_depth[i] = ok ? d : 0.0f;
    }
    f.valid = valid;
  } else {
    std::vector<bool> skip(65536, false);
    for (uint16_t s : options_.skip_classes) skip[s] = true;
    for (size_t i = 0; i < depth.num_pixels(); ++i) {
      float d = raw[i];
      if (!(d >= min_d && d <= max_d)) d = 0.0f;  // also NaN
      if (d > 0.0f && skip[in.labels->data()[i]]) {
        d = 0.0f;
        ++f.skipped;
      }
      if (d > 0.0f) ++f.valid;
      out_depth[i] = d;
    }
  }
  f.color_same_size = in.color != nullptr && in.color->width() == f.width && in.color->height() == f.height;
  if (in.color != nullptr && !in.color->empty() && impl_->color_w == in.color->width() &&
      impl_->color_h == in.color->height() && impl_->color_index.size() == depth.num_pixels()) {
    f.color_index.swap(impl_->color_index);
  } else if (in.color != nullptr && !in.color->empty()) {
    impl_->color_w = in.color->width();
    impl_->color_h = in.color->height();
    f.color_index.resize(depth.num_pixels());
    const double sx = static_cast<double>(in.color->width()) / f.width;
    const double sy = static_cast<double>(in.color->height()) / f.height;
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) {
        const int cx = std::min(in.color->width() - 1, static_cast<int>((x + 0.5) * sx));
        const int cy = std::min(in.color->height() - 1, static_cast<int>((y + 0.5) * sy));
        f.color_index[static_cast<size_t>(y) * f.width + x] = cy * in.color->width() + cx;
      }
  }

  IntegrationStats stats;
  stats.prepare_ms = stage_watch.ElapsedMs();
  stats.valid_pixels = f.valid;
  stats.skipped_pixels = f.skipped;
  if (f.valid == 0) return stats;

  Context c;
  c.options = &options_;
  c.semantic = &semantic_;
  c.frame = &f;
  c.voxel_size = static_cast<float>(map->voxel_size());
  c.truncation = static_cast<float>(truncation);
  c.max_weight = options_.max_weight;
  const Rigid3d cam_from_world = in.world_from_cam.Inverse();
  c.cam_from_world_R = cam_from_world.rotation.toRotationMatrix().cast<float>();
  c.cam_from_world_t = cam_from_world.translation.cast<float>();
  c.world_from_cam_R = in.world_from_cam.rotation.toRotationMatrix().cast<float>();
  c.world_from_cam_t = in.world_from_cam.translation.cast<float>();

  const int threads = options_.num_threads > 0 ? options_.num_threads : tbb::task_arena::automatic;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    stage_watch.Restart();
    // Projective: points of every 4th pixel (Open3D's depth_sampling_stride); ray casting: every
    // pixel, so that every voxel a ray visits has its block.
    const int stride = options_.type == IntegratorType::kProjective ? 4 : 1;
    const std::vector<BlockIndex> touched = TouchedBlocks(c, *map, stride);
    stats.blocks_touched = touched.size();
    std::vector<uint8_t> is_new;
    std::vector<uint8_t> keep;
    if (options_.type == IntegratorType::kProjective) {
      // Existing blocks are updated in place; missing ones only materialize when the band reaches them.
      std::vector<Block*> blocks(touched.size(), nullptr);
      for (size_t i = 0; i < touched.size(); ++i) {
        blocks[i] = map->FindBlock(touched[i]);
        if (blocks[i] != nullptr && semantic) blocks[i]->EnsureSemantic();
      }
      stats.allocate_ms = stage_watch.ElapsedMs();
      stage_watch.Restart();
      std::vector<std::unique_ptr<Block>> created;
      stats.voxel_updates = ProjectiveUpdate(c, touched, blocks, semantic, &created, &keep);
      for (size_t i = 0; i < touched.size(); ++i) {
        if (!created[i]) continue;
        Block* b = map->AllocateBlock(touched[i]);
        b->voxels = created[i]->voxels;
        b->semantic = std::move(created[i]->semantic);
        b->updated = true;
        ++stats.blocks_kept_new;
      }
      stats.update_ms = stage_watch.ElapsedMs();
      return;
    }
    std::vector<Block*> blocks = AllocateBlocks(touched, semantic, map, &is_new);
    stats.allocate_ms = stage_watch.ElapsedMs();
    stage_watch.Restart();
    {
      // Build the rays.
      std::vector<Ray> rays;
      const std::vector<float>& d = f.depth;
      if (options_.type == IntegratorType::kMerged) {
        // Bundle the pixels by (voxel of the point, label).
        struct Keyed {
          uint64_t key;
          uint32_t label;
          int pixel;
          bool operator<(const Keyed& o) const {
            return key != o.key ? key < o.key : (label != o.label ? label < o.label : pixel < o.pixel);
          }
        };
        std::vector<Keyed> keyed;
        keyed.reserve(f.valid);
        std::vector<Eigen::Vector3f> points(d.size());
        for (size_t i = 0; i < d.size(); ++i) {
          if (d[i] <= 0.0f) continue;
          const Eigen::Vector3f p = c.world_from_cam_R * (f.rays[i] * d[i]) + c.world_from_cam_t;
          points[i] = p;
          const float inv = 1.0f / c.voxel_size;
          keyed.push_back({PackKey(static_cast<int>(std::floor(p.x() * inv)), static_cast<int>(std::floor(p.y() * inv)),
                                   static_cast<int>(std::floor(p.z() * inv))),
                           in.labels != nullptr ? in.labels->data()[i] : 0u, static_cast<int>(i)});
        }
        tbb::parallel_sort(keyed.begin(), keyed.end());
        for (size_t s = 0; s < keyed.size();) {
          size_t e = s;
          Eigen::Vector3f sum = Eigen::Vector3f::Zero();
          float wsum = 0.0f, dsum = 0.0f;
          while (e < keyed.size() && keyed[e].key == keyed[s].key && keyed[e].label == keyed[s].label) {
            const int px = keyed[e].pixel;
            const float w = BaseWeight(options_, d[px]);
            sum += points[px] * w;
            dsum += d[px] * w;
            wsum += w;
            ++e;
          }
          // The bundle's attributes come from its pixel nearest to the mean point.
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
          rays.push_back({mean, best, dsum / wsum, wsum});
          s = e;
        }
      } else {
        rays.reserve(f.valid);
        std::unique_ptr<ApproxKeySet>& start_set = impl_->start_set;
        if (options_.type == IntegratorType::kFast) {
          if (!start_set) start_set = std::make_unique<ApproxKeySet>(18);
          start_set->Clear();
        }
        const float inv_sub = static_cast<float>(options_.start_voxel_subsampling) / c.voxel_size;
        for (size_t i = 0; i < d.size(); ++i) {
          if (d[i] <= 0.0f) continue;
          const Eigen::Vector3f p = c.world_from_cam_R * (f.rays[i] * d[i]) + c.world_from_cam_t;
          if (options_.type == IntegratorType::kFast &&
              !start_set->Insert(PackKey(static_cast<int>(std::floor(p.x() * inv_sub)),
                                         static_cast<int>(std::floor(p.y() * inv_sub)),
                                         static_cast<int>(std::floor(p.z() * inv_sub)))))
            continue;
          rays.push_back({p, static_cast<int>(i), d[i], BaseWeight(options_, d[i])});
        }
      }
      RayCaster caster{c, *map, impl_->locks};
      if (options_.type == IntegratorType::kFast) {
        if (!impl_->observed_set) impl_->observed_set = std::make_unique<ApproxKeySet>(20);
        impl_->observed_set->Clear();
        caster.observed = impl_->observed_set.get();
        caster.max_collisions = options_.max_consecutive_ray_collisions;
      }
      stats.rays = rays.size();
      tbb::combinable<size_t> updates([] { return size_t{0}; });
      tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
        size_t& n = updates.local();
        for (size_t i = r.begin(); i < r.end(); ++i) n += caster.Cast(rays[i]);
      });
      stats.voxel_updates = updates.combine(std::plus<size_t>());
      keep.assign(blocks.size(), 0);
      for (size_t i = 0; i < blocks.size(); ++i) keep[i] = blocks[i]->updated ? 1 : 0;
    }
    // Blocks allocated for this frame that received nothing near a surface are dropped again.
    for (size_t i = 0; i < blocks.size(); ++i) {
      if (is_new[i] && !keep[i])
        map->RemoveBlock(touched[i]);
      else if (is_new[i])
        ++stats.blocks_kept_new;
    }
    stats.update_ms = stage_watch.ElapsedMs();
  });
  return stats;
}

}  // namespace semslam::mapping
