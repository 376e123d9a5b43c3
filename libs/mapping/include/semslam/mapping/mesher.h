// Marching cubes over a TsdfMap, incremental per block: only blocks that changed since the last
// Update (and the neighbours whose cubes read their voxels) are re-meshed. Vertices sit on the
// grid edges between voxel centres and are welded across cubes and blocks by edge id, so the
// extracted mesh is one connected, indexed triangle mesh. Per-vertex colour, label, label
// confidence and instance come from the voxels of the edge (colour interpolated, the rest from
// the voxel nearer to the surface). Triangles face the free side (positive distance).
//
// The case table is generated at start-up from the corner signs (face segments chained into
// loops, ambiguous faces resolved by separating the positive corners), so neighbouring cubes
// always agree on a shared face and the surface has no cracks.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "semslam/core/label_set.h"
#include "semslam/core/mesh.h"
#include "semslam/core/status.h"
#include "semslam/mapping/tsdf_map.h"

namespace semslam::mapping {

enum class MeshColorMode {
  kRgb,         // fused colour
  kSemantic,    // label set colour of the most likely label
  kConfidence,  // posterior of the most likely label, dark red (0) -> yellow -> white (1)
};
const char* MeshColorModeName(MeshColorMode mode);
Expected<MeshColorMode> ParseMeshColorMode(const std::string& name);  // "rgb", "semantic", "confidence"

struct MesherOptions {
  // Minimum weight per layer: a cube is meshed only when all 8 voxels have TSDF weight >= min_weight
  // (no surfaces from barely seen voxels); a voxel's colour counts when its colour weight is
  // >= min_color_weight (otherwise the other voxel of the edge, else grey 128); its label counts
  // when it has >= min_label_observations label measurements (otherwise label 0, confidence 0).
  float min_weight = 1e-4f;
  float min_color_weight = 1e-4f;
  int min_label_observations = 1;
  MeshColorMode color_mode = MeshColorMode::kRgb;
  LabelSet label_set = IndoorLabelSet();  // colours for kSemantic
  bool compute_normals = true;            // area-weighted vertex normals
  int num_threads = 0;                    // 0 = all hardware threads

  Status Check() const;
};

struct MeshVertexData {
  uint64_t edge_key = 0;  // global grid edge id (for welding): the voxel the edge starts at
  uint8_t edge_axis = 0;  // and its axis (0 x, 1 y, 2 z)
  Eigen::Vector3f position;
  std::array<uint8_t, 3> rgb{128, 128, 128};
  uint16_t label = 0;
  float confidence = 0.0f;
  uint32_t instance = 0;
};

struct BlockMesh {
  std::vector<MeshVertexData> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;  // indices into vertices
};

class Mesher {
 public:
  explicit Mesher(MesherOptions options = {});
  const MesherOptions& options() const { return options_; }

  // Re-meshes the blocks the map flags as updated (and their -x/-y/-z neighbours), taking the
  // flags. Returns the number of blocks meshed.
  size_t Update(TsdfMap* map);
  // Re-meshes every block (no flags used or cleared).
  size_t MeshAll(const TsdfMap& map);
  void Clear() { blocks_.clear(); }

  // The welded mesh of all block meshes, in sorted block order (deterministic).
  Mesh Extract() const;
  size_t num_block_meshes() const { return blocks_.size(); }

 private:
  void MeshBlocks(const TsdfMap& map, const std::vector<BlockIndex>& blocks);

  MesherOptions options_;
  std::unordered_map<BlockIndex, BlockMesh, BlockIndexHash> blocks_;
};

// Meshes one block of the map (exposed for tests and benchmarks).
BlockMesh MeshBlock(const TsdfMap& map, const BlockIndex& index, const MesherOptions& options);

// Convenience: meshes the whole map once.
Mesh ExtractMesh(const TsdfMap& map, const MesherOptions& options = {});

}  // namespace semslam::mapping
