// Sparse voxel map: blocks of 8^3 voxels in a spatial hash. Each voxel carries a truncated
// signed distance (metres, positive in front of the surface), its fusion weight, a colour with
// its own weight, and (when semantics are fused) a semantic voxel: a bounded top-k label
// distribution in log-probabilities with a floor for every label not stored, plus an instance
// id with a vote count. Voxel (i, j, k) has its centre at ((i, j, k) + 0.5) * voxel_size.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace semslam::mapping {

constexpr int kBlockSize = 8;  // voxels per block side
constexpr int kVoxelsPerBlock = kBlockSize * kBlockSize * kBlockSize;
// Grid indices the integrators and the mesher handle: |voxel index| <= kMaxVoxelIndex on every
// axis, i.e. the 21-bit keys (+-2^20) less two blocks of margin (+-10.5 km at 1 cm voxels). The
// integrators refuse a frame that could reach beyond it (TsdfIntegratorBase::Integrate).
constexpr int kMaxVoxelIndex = (1 << 20) - 2 * kBlockSize;
constexpr int kSemanticTopK = 4;       // label entries stored per voxel
constexpr uint16_t kNoLabel = 0xFFFF;  // empty top-k slot

struct TsdfVoxel {
  float distance = 0.0f;      // metres, clamped to [-truncation, truncation]
  float weight = 0.0f;        // 0 = never observed
  float color_weight = 0.0f;  // weight of the colour average (voxels inside the band only)
  std::array<uint8_t, 3> rgb{0, 0, 0};
  uint8_t reserved = 0;
};
static_assert(sizeof(TsdfVoxel) == 16, "TsdfVoxel layout");

// Label distribution of one voxel: log-probabilities relative to the most likely label (the
// maximum entry is kept at 0 after every update). Labels not in `label` all share
// `floor_log_prob`. An empty voxel is the uniform prior (floor 0, no entries).
struct SemanticVoxel {
  std::array<float, kSemanticTopK> log_prob{};
  std::array<uint16_t, kSemanticTopK> label{kNoLabel, kNoLabel, kNoLabel, kNoLabel};
  float floor_log_prob = 0.0f;
  uint32_t instance = 0;  // 0 = none
  uint16_t instance_votes = 0;
  uint16_t observations = 0;  // label measurements fused (saturating)
};

struct BlockIndex {
  int x = 0, y = 0, z = 0;
  bool operator==(const BlockIndex& o) const { return x == o.x && y == o.y && z == o.z; }
  bool operator!=(const BlockIndex& o) const { return !(*this == o); }
  bool operator<(const BlockIndex& o) const { return x != o.x ? x < o.x : (y != o.y ? y < o.y : z < o.z); }
};

struct BlockIndexHash {
  size_t operator()(const BlockIndex& b) const {
    uint64_t h = (static_cast<uint64_t>(static_cast<uint32_t>(b.x)) * 0x9E3779B97F4A7C15ULL) ^
                 (static_cast<uint64_t>(static_cast<uint32_t>(b.y)) * 0xC2B2AE3D27D4EB4FULL) ^
                 (static_cast<uint64_t>(static_cast<uint32_t>(b.z)) * 0x165667B19E3779F9ULL);
    h ^= h >> 29;
    return static_cast<size_t>(h);
  }
};

// Index of a voxel in the whole grid.
using VoxelIndex = Eigen::Vector3i;

inline int FloorDiv(int a, int b) { return (a >= 0) ? a / b : -((-a + b - 1) / b); }
inline int LinearVoxelIndex(int x, int y, int z) { return x + kBlockSize * (y + kBlockSize * z); }

struct Block {
  BlockIndex index;
  std::array<TsdfVoxel, kVoxelsPerBlock> voxels{};
  std::unique_ptr<std::array<SemanticVoxel, kVoxelsPerBlock>> semantic;  // null until labels fused
  bool updated = false;  // set by integrators, cleared by TsdfMap::TakeUpdatedBlocks

  TsdfVoxel& voxel(int x, int y, int z) { return voxels[LinearVoxelIndex(x, y, z)]; }
  const TsdfVoxel& voxel(int x, int y, int z) const { return voxels[LinearVoxelIndex(x, y, z)]; }
  void EnsureSemantic();
};

class TsdfMap {
 public:
  // voxel_size_m must be > 0 and finite (SEMSLAM_CHECK: callers check user input first).
  explicit TsdfMap(double voxel_size_m);
  TsdfMap(TsdfMap&&) = default;
  TsdfMap& operator=(TsdfMap&&) = default;

  double voxel_size() const { return voxel_size_; }
  double block_size() const { return voxel_size_ * kBlockSize; }
  // Number of classes the semantic layer normalizes over (0 until semantics are fused).
  int semantic_num_classes() const { return semantic_num_classes_; }
  void set_semantic_num_classes(int n) { semantic_num_classes_ = n; }
  // Truncation distance the map was fused with (metres; 0 until the first integration).
  double truncation_m() const { return truncation_m_; }
  void set_truncation_m(double t) { truncation_m_ = t; }

  size_t num_blocks() const { return blocks_.size(); }
  bool empty() const { return blocks_.empty(); }
  Block* FindBlock(const BlockIndex& index);
  const Block* FindBlock(const BlockIndex& index) const;
  // Returns the block, creating an empty one when missing. Not thread-safe.
  Block* AllocateBlock(const BlockIndex& index);
  bool RemoveBlock(const BlockIndex& index) { return blocks_.erase(index) > 0; }
  void Clear() { blocks_.clear(); }
  // Block indices in sorted order (deterministic iteration).
  std::vector<BlockIndex> SortedBlockIndices() const;
  void ForEachBlock(const std::function<void(const Block&)>& fn) const;
  void ForEachBlock(const std::function<void(Block&)>& fn);

  // Blocks whose voxels changed since the last call; clears their `updated` flags.
  std::vector<BlockIndex> TakeUpdatedBlocks();

  // p / voxel size must lie within int range (the integrators keep it within kMaxVoxelIndex).
  VoxelIndex VoxelIndexOf(const Eigen::Vector3d& p) const;
  Eigen::Vector3d VoxelCenter(const VoxelIndex& v) const;
  static BlockIndex BlockOf(const VoxelIndex& v);
  const TsdfVoxel* FindVoxel(const VoxelIndex& v) const;
  const SemanticVoxel* FindSemanticVoxel(const VoxelIndex& v) const;

  size_t num_observed_voxels(float min_weight = 0.0f) const;  // voxels with weight > min_weight
  size_t MemoryBytes() const;

  // Exact equality of every block, voxel and parameter (for save/reload tests).
  bool operator==(const TsdfMap& other) const;

 private:
  double voxel_size_;
  int semantic_num_classes_ = 0;
  double truncation_m_ = 0.0;
  std::unordered_map<BlockIndex, std::unique_ptr<Block>, BlockIndexHash> blocks_;
};

}  // namespace semslam::mapping
