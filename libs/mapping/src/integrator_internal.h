// Internal pieces the TSDF integrators share (not installed): the prepared frame, the per-frame
// context, the one voxel update, the block sets and the band-block collection.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/camera.h"
#include "semslam/mapping/integrator.h"
#include "semslam/mapping/semantic.h"
#include "semslam/mapping/tsdf_map.h"
#include "semslam/mapping/weighting.h"

namespace semslam::mapping::internal {

inline uint64_t PackKey(int x, int y, int z) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(x) & 0x1FFFFF) << 42) |
         (static_cast<uint64_t>(static_cast<uint32_t>(y) & 0x1FFFFF) << 21) |
         (static_cast<uint64_t>(static_cast<uint32_t>(z) & 0x1FFFFF));
}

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

// One frame after the shared depth preparation: views into the integrator's per-pixel buffers.
struct PreparedFrame {
  int width = 0, height = 0;
  size_t num_pixels = 0;
  const float* depth = nullptr;            // valid depth (m) or 0 (out of range, NaN, skipped class)
  const Eigen::Vector3f* rays = nullptr;   // per pixel, z = 1, camera frame
  const float* ray_norm = nullptr;         // |ray|
  float ray_extent = 1.0f;                 // sqrt(max |ray.x|^2 + max |ray.y|^2 + 1): bounds any ray of the frustum
  const int* color_index = nullptr;        // pixel -> colour pixel index; null: no colour this frame
  bool color_same_size = false;            // colour pixel index == depth pixel index
  const FrameInput* input = nullptr;
  bool semantic = false;  // the frame carries labels, distributions or instances
  size_t valid = 0, skipped = 0;
};

// The shared depth preparation: valid depths per pixel, the pixel rays (cached per camera) and the
// depth -> colour pixel map (cached per colour size). Owns the buffers a PreparedFrame points into.
class FramePreparer {
 public:
  // in must have been checked (sizes); the result stays valid until the next call.
  PreparedFrame Prepare(const FrameInput& in, const IntegratorOptions& options, bool semantic);

 private:
  void UpdateRays(const Camera& camera, size_t num_pixels);
  void PrepareDepth(const FrameInput& in, const IntegratorOptions& options, PreparedFrame* f);
  void UpdateColorIndex(const FrameInput& in, PreparedFrame* f);

  Camera ray_camera_;
  std::vector<Eigen::Vector3f> rays_;
  std::vector<float> ray_norm_;
  float ray_extent_ = 1.0f;
  std::vector<float> depth_;
  int color_w_ = 0, color_h_ = 0;
  std::vector<int> color_index_;
};

// Per-frame constants every integrator reads.
struct FrameContext {
  const IntegratorOptions* options;
  const SemanticOptions* semantic;
  const PreparedFrame* frame;
  float voxel_size;
  float truncation;
  float max_weight;
  TsdfWeighting weighting;
  Eigen::Matrix3f cam_from_world_R;
  Eigen::Vector3f cam_from_world_t;
  Eigen::Matrix3f world_from_cam_R;
  Eigen::Vector3f world_from_cam_t;
};

// Fails (kInvalidArgument) when the frame could reach a grid index beyond kMaxVoxelIndex (or, for
// the fast integrator, sub-voxel cells its 21-bit start keys would alias): the camera +- its
// farthest valid point + truncation on every axis, in the map's voxels. Also fails on a
// non-finite pose. A frame without valid pixels passes.
Status CheckFrameInGrid(const PreparedFrame& f, const IntegratorOptions& options, const TsdfMap& map,
                        double truncation_m);

FrameContext MakeFrameContext(const IntegratorOptions& options, const SemanticOptions& semantic,
                              const PreparedFrame& frame, const TsdfMap& map, double truncation_m);

// The voxel update every integrator applies: a weighted running average of the truncated signed
// distance (weight capped at max_weight), and inside the band the colour (own weight, same cap)
// and the semantic measurement of the pixel.
class VoxelUpdater {
 public:
  explicit VoxelUpdater(const FrameContext& c);

  // Fuses signed distance sdf (>= -truncation) of weight w > 0, seen by `pixel`, into v (and sv
  // when non-null and the frame carries semantics). Returns true when the voxel lies inside the
  // band (sdf < truncation).
  inline bool Apply(TsdfVoxel& v, float sdf, float w, int pixel, SemanticVoxel* sv) const {
    const float dist = std::min(sdf, trunc_);
    const float new_weight = v.weight + w;
    v.distance = (v.distance * v.weight + dist * w) / new_weight;
    v.weight = std::min(new_weight, max_weight_);
    if (sdf >= trunc_) return false;
    if (color_ != nullptr) {
      const int ci = color_index_ != nullptr ? color_index_[pixel] : pixel;
      if (ci >= 0) {
        const uint8_t* rgb = color_ + static_cast<size_t>(ci) * 3;
        const float cw = v.color_weight + w;
        const float inv = 1.0f / cw;
        const float a = v.color_weight * inv, b = w * inv;
        // a + b = 1, so the blend of two values in [0, 255] stays in [0, 255.5).
        v.rgb[0] = static_cast<uint8_t>(a * v.rgb[0] + b * rgb[0] + 0.5f);
        v.rgb[1] = static_cast<uint8_t>(a * v.rgb[1] + b * rgb[1] + 0.5f);
        v.rgb[2] = static_cast<uint8_t>(a * v.rgb[2] + b * rgb[2] + 0.5f);
        v.color_weight = std::min(cw, max_weight_);
      }
    }
    if (sv != nullptr && semantic_frame_) FuseSemantics(pixel, sv);
    return true;
  }

 private:
  void FuseSemantics(int pixel, SemanticVoxel* sv) const;

  const FrameInput* input_;
  const SemanticOptions* semantic_;
  bool semantic_frame_;
  float trunc_, max_weight_;
  const uint8_t* color_;     // null: no colour
  const int* color_index_;   // null: colour pixel = depth pixel
};

// ---- Band blocks -----------------------------------------------------------------------------
// The blocks a frame's integrator visits (sorted, unique). With space carving: the blocks of the
// frustum of every 8x8 pixel tile between min depth and the tile's farthest depth + truncation,
// sliced no longer than a block (a conservative superset of every ray from min depth to the band's
// end). Without carving:
// - BandBlocksAlongRays (projective): from every `stride`-th pixel in both directions, every block
//   the pixel's band segment (point -/+ truncation along the ray) crosses, walked exactly on the
//   block grid (like Open3D's stride-4 allocation it may miss a block only skipped pixels reach);
// - BandBlocksAroundPoints (ray casters): from every pixel, the blocks within a cube of half-size
//   truncation around its point, which holds every voxel the pixel's ray visits.
std::vector<BlockIndex> BandBlocksAlongRays(const FrameContext& c, const TsdfMap& map, int stride);
std::vector<BlockIndex> BandBlocksAroundPoints(const FrameContext& c, const TsdfMap& map);

}  // namespace semslam::mapping::internal
