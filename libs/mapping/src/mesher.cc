#include "semslam/mapping/mesher.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <Eigen/Geometry>

#include "semslam/core/check.h"
#include "semslam/mapping/semantic.h"

namespace semslam::mapping {

const char* MeshColorModeName(MeshColorMode mode) {
  switch (mode) {
    case MeshColorMode::kRgb:
      return "rgb";
    case MeshColorMode::kSemantic:
      return "semantic";
    case MeshColorMode::kConfidence:
      return "confidence";
  }
  return "?";
}

Expected<MeshColorMode> ParseMeshColorMode(const std::string& name) {
  for (MeshColorMode m : {MeshColorMode::kRgb, MeshColorMode::kSemantic, MeshColorMode::kConfidence})
    if (name == MeshColorModeName(m)) return m;
  return InvalidArgument(fmt::format("unknown mesh colour mode '{}' (expected rgb, semantic or confidence)", name));
}

Status MesherOptions::Check() const {
  if (!(min_weight > 0.0f)) return InvalidArgument(fmt::format("mesher min_weight must be > 0, got {}", min_weight));
  if (!(min_color_weight >= 0.0f))
    return InvalidArgument(fmt::format("mesher min_color_weight must be >= 0, got {}", min_color_weight));
  if (min_label_observations < 0)
    return InvalidArgument(fmt::format("mesher min_label_observations must be >= 0, got {}", min_label_observations));
  if (num_threads < 0) return InvalidArgument(fmt::format("mesher num_threads must be >= 0, got {}", num_threads));
  return Status::Ok();
}

namespace {

// ---- Case table, generated from the corner signs --------------------------------------------
// Corner c of a cube sits at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1). Bit c of a case is set
// when corner c is inside (negative distance).
struct Edge {
  int a, b;  // corners, a is the lower one (the bit of the axis is 0 in a)
  int axis;
};

struct CaseTable {
  std::array<Edge, 12> edges;
  int edge_of[8][8];
  std::array<std::vector<std::array<int, 3>>, 256> triangles;  // edge ids per triangle

  CaseTable() {
    int n = 0;
    for (int a = 0; a < 8; ++a)
      for (int b = 0; b < 8; ++b) edge_of[a][b] = -1;
    for (int a = 0; a < 8; ++a)
      for (int axis = 0; axis < 3; ++axis) {
        if (a & (1 << axis)) continue;
        const int b = a | (1 << axis);
        edges[n] = {a, b, axis};
        edge_of[a][b] = edge_of[b][a] = n;
        ++n;
      }
    for (int c = 0; c < 256; ++c) Build(c);
  }

  static Eigen::Vector3d Corner(int c) { return Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1); }
  Eigen::Vector3d Mid(int e) const { return 0.5 * (Corner(edges[e].a) + Corner(edges[e].b)); }

  void Build(int cfg) {
    auto inside = [cfg](int corner) { return (cfg >> corner) & 1; };
    int next[12];
    for (int& v : next) v = -1;
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        // Corners of the face in cyclic order in the (u, v) plane.
        int q[4];
        const int uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int i = 0; i < 4; ++i) q[i] = (side << axis) | (uv[i][0] << u) | (uv[i][1] << v);
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        normal[axis] = side ? 1.0 : -1.0;
        int crossed[4];
        int num_crossed = 0;
        for (int i = 0; i < 4; ++i) {
          crossed[i] = inside(q[i]) != inside(q[(i + 1) % 4]);
          num_crossed += crossed[i];
        }
        std::vector<std::array<int, 3>> segments;  // (edge A, edge B, outside reference corner)
        if (num_crossed == 2) {
          int e[2], k = 0, outside_corner = -1;
          for (int i = 0; i < 4; ++i) {
            if (crossed[i]) e[k++] = edge_of[q[i]][q[(i + 1) % 4]];
            if (!inside(q[i])) outside_corner = q[i];
          }
          segments.push_back({e[0], e[1], outside_corner});
        } else if (num_crossed == 4) {
          // Ambiguous face: every outside corner is cut off on its own.
          for (int i = 0; i < 4; ++i) {
            if (inside(q[i])) continue;
            const int prev = edge_of[q[(i + 3) % 4]][q[i]];
            const int nxt = edge_of[q[i]][q[(i + 1) % 4]];
            segments.push_back({prev, nxt, q[i]});
          }
        }
        for (const auto& s : segments) {
          const Eigen::Vector3d a = Mid(s[0]), b = Mid(s[1]);
          // Orient so that normal x direction points to the outside corner: the loop then runs
          // counter-clockwise seen from the outside, and triangles face the free side.
          const bool keep = normal.cross(b - a).dot(Corner(s[2]) - a) > 0.0;
          if (keep)
            next[s[0]] = s[1];
          else
            next[s[1]] = s[0];
        }
      }
    }
    bool used[12] = {false};
    for (int start = 0; start < 12; ++start) {
      if (next[start] < 0 || used[start]) continue;
      std::vector<int> loop;
      int e = start;
      while (e >= 0 && !used[e]) {
        used[e] = true;
        loop.push_back(e);
        e = next[e];
      }
      for (size_t i = 1; i + 1 < loop.size(); ++i) triangles[cfg].push_back({loop[0], loop[i], loop[i + 1]});
    }
  }
};

const CaseTable& Table() {
  static const CaseTable table;
  return table;
}

// The voxel an edge starts at, 21 bits per coordinate (+-2^20 voxels, which holds kMaxVoxelIndex
// and its +1 neighbours); the edge's axis is kept beside it (MeshVertexData::edge_axis).
uint64_t EdgeKey(int x, int y, int z) {
  constexpr int kOffset = 1 << 20;
  return (static_cast<uint64_t>(static_cast<uint32_t>(x + kOffset) & 0x1FFFFF) << 42) |
         (static_cast<uint64_t>(static_cast<uint32_t>(y + kOffset) & 0x1FFFFF) << 21) |
         (static_cast<uint64_t>(static_cast<uint32_t>(z + kOffset) & 0x1FFFFF));
}

std::array<uint8_t, 3> ConfidenceColor(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  // dark red -> red -> yellow -> white
  const float r = std::min(1.0f, 0.3f + 2.1f * c);
  const float g = std::clamp(2.0f * c - 0.5f, 0.0f, 1.0f);
  const float b = std::clamp(3.0f * c - 2.0f, 0.0f, 1.0f);
  return {static_cast<uint8_t>(r * 255.0f + 0.5f), static_cast<uint8_t>(g * 255.0f + 0.5f),
          static_cast<uint8_t>(b * 255.0f + 0.5f)};
}

}  // namespace

namespace {

// Marching cubes over one block: the cubes between voxel centres (i .. i + 1 per axis) whose
// lower corner lies in the block, reading the +x/+y/+z neighbour blocks for the boundary cubes.
class BlockMesher {
 public:
  BlockMesher(const TsdfMap& map, const BlockIndex& index, const MesherOptions& options)
      : options_(options),
        table_(Table()),
        vs_(static_cast<float>(map.voxel_size())),
        gx0_(index.x * kBlockSize),
        gy0_(index.y * kBlockSize),
        gz0_(index.z * kBlockSize),
        num_classes_(map.semantic_num_classes()),
        vertex_of_(static_cast<size_t>(N) * N * N * 3, -1) {
    GatherVoxels(map, index);
  }

  // Triangles of every cube whose 8 voxels are observed and whose corners change sign.
  BlockMesh March() {
    for (int z = 0; z < kBlockSize; ++z)
      for (int y = 0; y < kBlockSize; ++y)
        for (int x = 0; x < kBlockSize; ++x) {
          const int cfg = CubeCase(x, y, z);
          if (cfg <= 0 || cfg == 255) continue;
          for (const auto& tri : table_.triangles[cfg]) {
            std::array<uint32_t, 3> t{Vertex(x, y, z, tri[0]), Vertex(x, y, z, tri[1]), Vertex(x, y, z, tri[2])};
            out_.triangles.push_back(t);
          }
        }
    return std::move(out_);
  }

 private:
  static constexpr int N = kBlockSize + 1;

  // Voxels of this block and of the +x/+y/+z neighbours the boundary cubes read; voxels below the
  // minimum weight count as unobserved (null).
  void GatherVoxels(const TsdfMap& map, const BlockIndex& index) {
    const Block* nb[2][2][2];
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx)
          nb[dx][dy][dz] = map.FindBlock(BlockIndex{index.x + dx, index.y + dy, index.z + dz});
    for (int z = 0; z < N; ++z)
      for (int y = 0; y < N; ++y)
        for (int x = 0; x < N; ++x) {
          const int bx = x / kBlockSize, by = y / kBlockSize, bz = z / kBlockSize;
          const Block* b = nb[bx][by][bz];
          vox_[x][y][z] = nullptr;
          sem_[x][y][z] = nullptr;
          if (b == nullptr) continue;
          const int lin = LinearVoxelIndex(x - bx * kBlockSize, y - by * kBlockSize, z - bz * kBlockSize);
          sem_[x][y][z] = b->semantic ? &(*b->semantic)[lin] : nullptr;
          const TsdfVoxel* v = &b->voxels[lin];
          vox_[x][y][z] = v->weight >= options_.min_weight ? v : nullptr;
        }
  }

  // The case (bit c set: corner c inside) of cube (x, y, z), or -1 when a corner is unobserved.
  int CubeCase(int x, int y, int z) const {
    int cfg = 0;
    for (int c = 0; c < 8; ++c) {
      const TsdfVoxel* v = vox_[x + (c & 1)][y + ((c >> 1) & 1)][z + ((c >> 2) & 1)];
      if (v == nullptr) return -1;
      if (v->distance < 0.0f) cfg |= 1 << c;
    }
    return cfg;
  }

  bool LabelOf(const SemanticVoxel* s, LabelPosterior* post) const {
    if (s == nullptr || num_classes_ <= 0 || s->observations < options_.min_label_observations ||
        s->observations == 0)
      return false;
    *post = MostLikelyLabel(*s, num_classes_);
    return true;
  }

  // Label, confidence and instance from the voxel nearer the surface (the other as fallback).
  void SetSemantics(const SemanticVoxel* sa, const SemanticVoxel* sb, float t, MeshVertexData* vd) const {
    const SemanticVoxel* first = t <= 0.5f ? sa : sb;
    const SemanticVoxel* second = t <= 0.5f ? sb : sa;
    LabelPosterior post;
    const SemanticVoxel* chosen = nullptr;
    if (LabelOf(first, &post))
      chosen = first;
    else if (LabelOf(second, &post))
      chosen = second;
    if (chosen != nullptr) {
      vd->label = post.label;
      vd->confidence = post.probability;
    }
    const SemanticVoxel* inst = (first != nullptr && first->instance != 0) ? first : second;
    if (inst != nullptr) vd->instance = inst->instance;
  }

  // The vertex on edge e of cube (x, y, z), created on first use (shared by the cubes of the edge).
  uint32_t Vertex(int x, int y, int z, int e) {
    const Edge& edge = table_.edges[e];
    const int ax = x + (edge.a & 1), ay = y + ((edge.a >> 1) & 1), az = z + ((edge.a >> 2) & 1);
    const size_t slot = ((static_cast<size_t>(az) * N + ay) * N + ax) * 3 + edge.axis;
    if (vertex_of_[slot] >= 0) return static_cast<uint32_t>(vertex_of_[slot]);
    const int bx = x + (edge.b & 1), by = y + ((edge.b >> 1) & 1), bz = z + ((edge.b >> 2) & 1);
    const TsdfVoxel& va = *vox_[ax][ay][az];
    const TsdfVoxel& vb = *vox_[bx][by][bz];
    const float t = va.distance / (va.distance - vb.distance);
    MeshVertexData vd;
    vd.edge_key = EdgeKey(gx0_ + ax, gy0_ + ay, gz0_ + az);
    vd.edge_axis = static_cast<uint8_t>(edge.axis);
    Eigen::Vector3f pa((gx0_ + ax + 0.5f) * vs_, (gy0_ + ay + 0.5f) * vs_, (gz0_ + az + 0.5f) * vs_);
    pa[edge.axis] += t * vs_;
    vd.position = pa;
    const bool ca = va.color_weight >= options_.min_color_weight && va.color_weight > 0.0f;
    const bool cb = vb.color_weight >= options_.min_color_weight && vb.color_weight > 0.0f;
    if (ca && cb) {
      for (int k = 0; k < 3; ++k) vd.rgb[k] = static_cast<uint8_t>(std::lround((1.0f - t) * va.rgb[k] + t * vb.rgb[k]));
    } else if (ca) {
      vd.rgb = va.rgb;
    } else if (cb) {
      vd.rgb = vb.rgb;
    }
    SetSemantics(sem_[ax][ay][az], sem_[bx][by][bz], t, &vd);
    if (options_.color_mode == MeshColorMode::kSemantic)
      vd.rgb = options_.label_set.Color(vd.label);
    else if (options_.color_mode == MeshColorMode::kConfidence)
      vd.rgb = ConfidenceColor(vd.confidence);
    vertex_of_[slot] = static_cast<int32_t>(out_.vertices.size());
    out_.vertices.push_back(vd);
    return static_cast<uint32_t>(out_.vertices.size() - 1);
  }

  const MesherOptions& options_;
  const CaseTable& table_;
  const float vs_;
  const int gx0_, gy0_, gz0_;
  const int num_classes_;
  const TsdfVoxel* vox_[N][N][N];
  const SemanticVoxel* sem_[N][N][N];
  std::vector<int32_t> vertex_of_;
  BlockMesh out_;
};

}  // namespace

BlockMesh MeshBlock(const TsdfMap& map, const BlockIndex& index, const MesherOptions& options) {
  if (map.FindBlock(index) == nullptr) return BlockMesh{};
  return BlockMesher(map, index, options).March();
}

Mesher::Mesher(MesherOptions options) : options_(std::move(options)) {}

void Mesher::MeshBlocks(const TsdfMap& map, const std::vector<BlockIndex>& blocks) {
  std::vector<BlockMesh> meshes(blocks.size());
  const int threads = options_.num_threads > 0 ? options_.num_threads : tbb::task_arena::automatic;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks.size(), 4), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i < r.end(); ++i) meshes[i] = MeshBlock(map, blocks[i], options_);
    });
  });
  for (size_t i = 0; i < blocks.size(); ++i) {
    if (meshes[i].triangles.empty())
      blocks_.erase(blocks[i]);
    else
      blocks_[blocks[i]] = std::move(meshes[i]);
  }
}

size_t Mesher::Update(TsdfMap* map) {
  SEMSLAM_CHECK_MSG(map != nullptr, "Mesher::Update: map is null");
  const std::vector<BlockIndex> dirty = map->TakeUpdatedBlocks();
  std::vector<BlockIndex> todo;
  todo.reserve(dirty.size() * 2);
  for (const BlockIndex& b : dirty)
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const BlockIndex n{b.x - dx, b.y - dy, b.z - dz};
          if (map->FindBlock(n) != nullptr) todo.push_back(n);
        }
  // Block meshes of blocks the map no longer has.
  for (auto it = blocks_.begin(); it != blocks_.end();) {
    if (map->FindBlock(it->first) == nullptr)
      it = blocks_.erase(it);
    else
      ++it;
  }
  std::sort(todo.begin(), todo.end());
  todo.erase(std::unique(todo.begin(), todo.end()), todo.end());
  MeshBlocks(*map, todo);
  return todo.size();
}

size_t Mesher::MeshAll(const TsdfMap& map) {
  blocks_.clear();
  const std::vector<BlockIndex> all = map.SortedBlockIndices();
  MeshBlocks(map, all);
  return all.size();
}

Mesh Mesher::Extract() const {
  std::vector<BlockIndex> order;
  order.reserve(blocks_.size());
  size_t total_vertices = 0, total_triangles = 0;
  for (const auto& kv : blocks_) {
    order.push_back(kv.first);
    total_vertices += kv.second.vertices.size();
    total_triangles += kv.second.triangles.size();
  }
  std::sort(order.begin(), order.end());
  Mesh mesh;
  mesh.vertices.reserve(total_vertices);
  mesh.colors.reserve(total_vertices);
  mesh.faces.reserve(total_triangles);
  std::unordered_map<uint64_t, uint32_t> welded[3];  // per edge axis
  for (auto& w : welded) w.reserve(total_vertices / 3 + 1);
  std::vector<uint32_t> remap;
  bool any_label = false, any_instance = false;
  std::vector<uint16_t> labels;
  std::vector<uint32_t> instances;
  std::vector<float> confidences;
  for (const BlockIndex& b : order) {
    const BlockMesh& bm = blocks_.at(b);
    remap.resize(bm.vertices.size());
    for (size_t i = 0; i < bm.vertices.size(); ++i) {
      const MeshVertexData& v = bm.vertices[i];
      auto [it, inserted] = welded[v.edge_axis].emplace(v.edge_key, static_cast<uint32_t>(mesh.vertices.size()));
      if (inserted) {
        mesh.vertices.push_back(v.position);
        mesh.colors.push_back(v.rgb);
        labels.push_back(v.label);
        instances.push_back(v.instance);
        confidences.push_back(v.confidence);
        any_label |= v.label != 0 || v.confidence > 0.0f;
        any_instance |= v.instance != 0;
      }
      remap[i] = it->second;
    }
    for (const auto& t : bm.triangles) mesh.faces.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
  }
  if (any_label) {
    mesh.labels = std::move(labels);
    mesh.confidences = std::move(confidences);
  }
  if (any_instance) mesh.instances = std::move(instances);
  if (options_.compute_normals) {
    mesh.normals.assign(mesh.vertices.size(), Eigen::Vector3f::Zero());
    for (const auto& f : mesh.faces) {
      const Eigen::Vector3f n =
          (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
      for (uint32_t i : f) mesh.normals[i] += n;
    }
    for (auto& n : mesh.normals) {
      const float len = n.norm();
      n = len > 0.0f ? Eigen::Vector3f(n / len) : Eigen::Vector3f(0, 0, 1);
    }
  }
  return mesh;
}

Mesh ExtractMesh(const TsdfMap& map, const MesherOptions& options) {
  Mesher mesher(options);
  mesher.MeshAll(map);
  return mesher.Extract();
}

}  // namespace semslam::mapping
