#include "semslam/mapping/tsdf_map.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "semslam/core/check.h"

namespace semslam::mapping {

void Block::EnsureSemantic() {
  if (!semantic) semantic = std::make_unique<std::array<SemanticVoxel, kVoxelsPerBlock>>();
}

TsdfMap::TsdfMap(double voxel_size_m) : voxel_size_(voxel_size_m) {
  SEMSLAM_CHECK_MSG(voxel_size_m > 0.0 && std::isfinite(voxel_size_m), "TsdfMap: voxel size must be > 0 and finite");
}

Block* TsdfMap::FindBlock(const BlockIndex& index) {
  auto it = blocks_.find(index);
  return it == blocks_.end() ? nullptr : it->second.get();
}

const Block* TsdfMap::FindBlock(const BlockIndex& index) const {
  auto it = blocks_.find(index);
  return it == blocks_.end() ? nullptr : it->second.get();
}

Block* TsdfMap::AllocateBlock(const BlockIndex& index) {
  auto& slot = blocks_[index];
  if (!slot) {
    slot = std::make_unique<Block>();
    slot->index = index;
  }
  return slot.get();
}

std::vector<BlockIndex> TsdfMap::SortedBlockIndices() const {
  std::vector<BlockIndex> out;
  out.reserve(blocks_.size());
  for (const auto& kv : blocks_) out.push_back(kv.first);
  std::sort(out.begin(), out.end());
  return out;
}

void TsdfMap::ForEachBlock(const std::function<void(const Block&)>& fn) const {
  for (const auto& kv : blocks_) fn(*kv.second);
}

void TsdfMap::ForEachBlock(const std::function<void(Block&)>& fn) {
  for (auto& kv : blocks_) fn(*kv.second);
}

std::vector<BlockIndex> TsdfMap::TakeUpdatedBlocks() {
  std::vector<BlockIndex> out;
  for (auto& kv : blocks_) {
    if (kv.second->updated) {
      out.push_back(kv.first);
      kv.second->updated = false;
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

VoxelIndex TsdfMap::VoxelIndexOf(const Eigen::Vector3d& p) const {
  return VoxelIndex(static_cast<int>(std::floor(p.x() / voxel_size_)),
                    static_cast<int>(std::floor(p.y() / voxel_size_)),
                    static_cast<int>(std::floor(p.z() / voxel_size_)));
}

Eigen::Vector3d TsdfMap::VoxelCenter(const VoxelIndex& v) const {
  return (v.cast<double>() + Eigen::Vector3d::Constant(0.5)) * voxel_size_;
}

BlockIndex TsdfMap::BlockOf(const VoxelIndex& v) {
  return BlockIndex{FloorDiv(v.x(), kBlockSize), FloorDiv(v.y(), kBlockSize), FloorDiv(v.z(), kBlockSize)};
}

const TsdfVoxel* TsdfMap::FindVoxel(const VoxelIndex& v) const {
  const BlockIndex b = BlockOf(v);
  const Block* block = FindBlock(b);
  if (block == nullptr) return nullptr;
  return &block->voxel(v.x() - b.x * kBlockSize, v.y() - b.y * kBlockSize, v.z() - b.z * kBlockSize);
}

const SemanticVoxel* TsdfMap::FindSemanticVoxel(const VoxelIndex& v) const {
  const BlockIndex b = BlockOf(v);
  const Block* block = FindBlock(b);
  if (block == nullptr || !block->semantic) return nullptr;
  return &(
      *block->semantic)[LinearVoxelIndex(v.x() - b.x * kBlockSize, v.y() - b.y * kBlockSize, v.z() - b.z * kBlockSize)];
}

size_t TsdfMap::num_observed_voxels(float min_weight) const {
  size_t n = 0;
  for (const auto& kv : blocks_)
    for (const auto& v : kv.second->voxels) n += v.weight > min_weight ? 1 : 0;
  return n;
}

size_t TsdfMap::MemoryBytes() const {
  size_t bytes = 0;
  for (const auto& kv : blocks_) {
    bytes += sizeof(Block) + sizeof(void*) * 4;
    if (kv.second->semantic) bytes += sizeof(SemanticVoxel) * kVoxelsPerBlock;
  }
  return bytes + blocks_.bucket_count() * sizeof(void*);
}

namespace {
bool SameSemantic(const SemanticVoxel& a, const SemanticVoxel& b) {
  return std::memcmp(a.log_prob.data(), b.log_prob.data(), sizeof(float) * kSemanticTopK) == 0 && a.label == b.label &&
         std::memcmp(&a.floor_log_prob, &b.floor_log_prob, sizeof(float)) == 0 && a.instance == b.instance &&
         a.instance_votes == b.instance_votes && a.observations == b.observations;
}
bool SameVoxel(const TsdfVoxel& a, const TsdfVoxel& b) {
  // Bitwise on the floats so that a lossless reload is checked exactly (also -0 vs 0).
  return std::memcmp(&a.distance, &b.distance, 4) == 0 && std::memcmp(&a.weight, &b.weight, 4) == 0 &&
         std::memcmp(&a.color_weight, &b.color_weight, 4) == 0 && a.rgb == b.rgb;
}
}  // namespace

bool TsdfMap::operator==(const TsdfMap& other) const {
  if (voxel_size_ != other.voxel_size_ || semantic_num_classes_ != other.semantic_num_classes_ ||
      truncation_m_ != other.truncation_m_ || blocks_.size() != other.blocks_.size())
    return false;
  for (const auto& kv : blocks_) {
    const Block* b = other.FindBlock(kv.first);
    if (b == nullptr) return false;
    const Block& a = *kv.second;
    for (int i = 0; i < kVoxelsPerBlock; ++i)
      if (!SameVoxel(a.voxels[i], b->voxels[i])) return false;
    if (static_cast<bool>(a.semantic) != static_cast<bool>(b->semantic)) return false;
    if (a.semantic)
      for (int i = 0; i < kVoxelsPerBlock; ++i)
        if (!SameSemantic((*a.semantic)[i], (*b->semantic)[i])) return false;
  }
  return true;
}

}  // namespace semslam::mapping
