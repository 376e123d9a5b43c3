// Known cells of a SemanticOctree and of a liboctomap OcTree as packed finest-level keys, and
// their difference: the equality checks of octree_test and octree_realdata_test.
#pragma once

#include <cstdint>
#include <unordered_map>

#include <octomap/OcTree.h>

#include "semslam/mapping/semantic_octree.h"

namespace semslam::mapping {

inline uint64_t OctreeTestPack(uint16_t x, uint16_t y, uint16_t z) {
  return static_cast<uint64_t>(x) | (static_cast<uint64_t>(y) << 16) | (static_cast<uint64_t>(z) << 32);
}

// Known cells of a map: packed key -> occupied.
inline std::unordered_map<uint64_t, bool> KnownCells(const SemanticOctree& map) {
  std::unordered_map<uint64_t, bool> cells;
  map.ForEachKnownCell([&](const OctreeCellKey& k, OctreeCellState s) {
    cells[OctreeTestPack(k.x, k.y, k.z)] = s == OctreeCellState::kOccupied;
  });
  return cells;
}

inline std::unordered_map<uint64_t, bool> KnownCells(const octomap::OcTree& tree) {
  std::unordered_map<uint64_t, bool> cells;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey base = it.getIndexKey();
    const int n = 1 << (tree.getTreeDepth() - it.getDepth());
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
          cells[OctreeTestPack(static_cast<uint16_t>(base[0] + x), static_cast<uint16_t>(base[1] + y),
                               static_cast<uint16_t>(base[2] + z))] = tree.isNodeOccupied(*it);
  }
  return cells;
}

struct CellDifference {
  size_t known_a = 0, known_b = 0, only_a = 0, only_b = 0, state_differs = 0;
};
inline CellDifference Compare(const std::unordered_map<uint64_t, bool>& a, const std::unordered_map<uint64_t, bool>& b) {
  CellDifference d;
  d.known_a = a.size();
  d.known_b = b.size();
  for (const auto& [k, occ] : a) {
    const auto it = b.find(k);
    if (it == b.end()) {
      ++d.only_a;
    } else if (it->second != occ) {
      ++d.state_differs;
    }
  }
  for (const auto& [k, occ] : b) d.only_b += a.count(k) == 0 ? 1 : 0;
  return d;
}

}  // namespace semslam::mapping
