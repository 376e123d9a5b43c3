// SemanticOctree on liboctomap (semantic_octree.h). OctoMap's headers stay in this file.
#include "semslam/mapping/semantic_octree.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OccupancyOcTreeBase.h>
#include <octomap/OcTreeNode.h>
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "semslam/core/check.h"
#include "semslam/core/file_util.h"

namespace semslam::mapping {
namespace {

constexpr const char* kOctreeTreeType = "SemslamSemanticOcTree";

// Leaf payload: OctoMap's log-odds (OcTreeNode::value), RGB with its fused weight and
// fuse_tsdf's bounded top-k label distribution (SemanticVoxel, fused with semantic.h).
class SemanticOcTreeNode : public octomap::OcTreeNode {
 public:
  SemanticOcTreeNode() = default;
  SemanticOcTreeNode(const SemanticOcTreeNode& rhs)
      : octomap::OcTreeNode(rhs), rgb(rhs.rgb), color_weight(rhs.color_weight), semantic(rhs.semantic) {}
  SemanticOcTreeNode& operator=(const SemanticOcTreeNode&) = delete;

  bool operator==(const SemanticOcTreeNode& o) const {
    return value == o.value && rgb == o.rgb && color_weight == o.color_weight &&
           semantic.observations == o.semantic.observations && semantic.label == o.semantic.label &&
           semantic.log_prob == o.semantic.log_prob && semantic.floor_log_prob == o.semantic.floor_log_prob;
  }
  void copyData(const SemanticOcTreeNode& from) {
    octomap::OcTreeNode::copyData(from);
    rgb = from.rgb;
    color_weight = from.color_weight;
    semantic = from.semantic;
  }
  std::istream& readData(std::istream& s) {
    s.read(reinterpret_cast<char*>(&value), sizeof(value));
    s.read(reinterpret_cast<char*>(rgb.data()), 3);
    s.read(reinterpret_cast<char*>(&color_weight), 1);
    s.read(reinterpret_cast<char*>(semantic.log_prob.data()), sizeof(semantic.log_prob));
    s.read(reinterpret_cast<char*>(semantic.label.data()), sizeof(semantic.label));
    s.read(reinterpret_cast<char*>(&semantic.floor_log_prob), sizeof(float));
    s.read(reinterpret_cast<char*>(&semantic.observations), sizeof(uint16_t));
    return s;
  }
  std::ostream& writeData(std::ostream& s) const {
    s.write(reinterpret_cast<const char*>(&value), sizeof(value));
    s.write(reinterpret_cast<const char*>(rgb.data()), 3);
    s.write(reinterpret_cast<const char*>(&color_weight), 1);
    s.write(reinterpret_cast<const char*>(semantic.log_prob.data()), sizeof(semantic.log_prob));
    s.write(reinterpret_cast<const char*>(semantic.label.data()), sizeof(semantic.label));
    s.write(reinterpret_cast<const char*>(&semantic.floor_log_prob), sizeof(float));
    s.write(reinterpret_cast<const char*>(&semantic.observations), sizeof(uint16_t));
    return s;
  }

  // Child access for the parallel update (SemanticOcTree::UpdateOctant), which counts the nodes it
  // creates itself instead of through OcTreeBaseImpl::createNodeChild's shared counter.
  SemanticOcTreeNode* Child(unsigned i) const {
    return children != nullptr ? static_cast<SemanticOcTreeNode*>(children[i]) : nullptr;
  }
  bool HasChildren() const {
    if (children == nullptr) return false;
    for (int i = 0; i < 8; ++i)
      if (children[i] != nullptr) return true;
    return false;
  }
  SemanticOcTreeNode* NewChild(unsigned i) {
    if (children == nullptr) {
      children = new octomap::AbstractOcTreeNode*[8];
      for (int k = 0; k < 8; ++k) children[k] = nullptr;
    }
    auto* child = new SemanticOcTreeNode();
    children[i] = child;
    return child;
  }

  std::array<uint8_t, 3> rgb{0, 0, 0};
  uint8_t color_weight = 0;  // scans fused into rgb (saturating)
  SemanticVoxel semantic;
};

class SemanticOcTree : public octomap::OccupancyOcTreeBase<SemanticOcTreeNode> {
 public:
  explicit SemanticOcTree(double resolution) : octomap::OccupancyOcTreeBase<SemanticOcTreeNode>(resolution) {}
  SemanticOcTree* create() const override { return new SemanticOcTree(resolution); }
  std::string getTreeType() const override { return kOctreeTreeType; }

  // updateNode(key, log_odds, lazy_eval = true) for every key, the keys split by the root's eight
  // children and each octant's keys updated in order by one task: the same tree as the sequential
  // calls (each subtree is touched by one task only; nodes are counted after the tasks).
  void UpdateLazyParallel(const std::vector<octomap::OcTreeKey>& keys, float log_odds) {
    if (keys.empty()) return;
    std::array<std::vector<octomap::OcTreeKey>, 8>& octants = octant_keys_;
    for (auto& v : octants) v.clear();
    for (const octomap::OcTreeKey& k : keys) octants[octomap::computeChildIdx(k, static_cast<int>(tree_depth) - 1)].push_back(k);
    bool root_created = false;
    if (root == nullptr) {
      root = new SemanticOcTreeNode();
      ++tree_size;
      root_created = true;
    }
    if (!root_created && !nodeHasChildren(root)) expandNode(root);  // a fully pruned tree
    std::array<bool, 8> created{};
    for (unsigned i = 0; i < 8; ++i)
      if (!octants[i].empty() && !nodeChildExists(root, i)) {
        createNodeChild(root, i);
        created[i] = true;
      }
    std::array<size_t, 8> new_nodes{};
    tbb::parallel_for(0u, 8u, [&](unsigned i) {
      if (!octants[i].empty()) new_nodes[i] = UpdateOctant(getNodeChild(root, i), created[i], octants[i], log_odds);
    });
    for (size_t n : new_nodes) tree_size += n;
    size_changed = true;
  }

 private:
  // The keys under one depth-1 node: descend (expanding pruned leaves, creating missing children)
  // and update the leaf's log-odds with clamping, skipping leaves already at the clamping bound as
  // updateNode's early abort does. Returns the nodes created. Consecutive keys share the path
  // above their highest differing key bit: the descent resumes from the previous key's node there
  // (nodes are only added during the update, so the shared part of the path is the same nodes).
  size_t UpdateOctant(SemanticOcTreeNode* top, bool top_created, const std::vector<octomap::OcTreeKey>& keys,
                      float log_odds) const {
    size_t created_nodes = 0;
    std::array<SemanticOcTreeNode*, 17> path{};  // path[d]: the previous key's node at depth d
    unsigned reached = 0;                        // the deepest depth the previous key's descent began at
    octomap::OcTreeKey prev;
    for (const octomap::OcTreeKey& k : keys) {
      SemanticOcTreeNode* node = top;
      bool just_created = top_created;
      unsigned depth = 1;
      if (reached > 0) {
        const unsigned diff = static_cast<unsigned>((k[0] ^ prev[0]) | (k[1] ^ prev[1]) | (k[2] ^ prev[2]));
        const unsigned highest_bit = diff != 0 ? 31u - static_cast<unsigned>(__builtin_clz(diff)) : 0u;
        const unsigned shared = tree_depth - 1 > highest_bit ? tree_depth - 1 - highest_bit : 1u;
        depth = std::max(1u, std::min(shared, reached));
        node = path[depth];
        just_created = false;  // the path's nodes below the top were reached through existing children
      }
      prev = k;
      for (; depth < tree_depth; ++depth) {
        path[depth] = node;
        reached = depth;
        if (!node->HasChildren() && !just_created &&
            ((log_odds >= 0 && node->getLogOdds() >= clamping_thres_max) ||
             (log_odds <= 0 && node->getLogOdds() <= clamping_thres_min))) {
          node = nullptr;  // a pruned leaf at the bound: no change
          break;
        }
        const unsigned pos = octomap::computeChildIdx(k, static_cast<int>(tree_depth - 1 - depth));
        SemanticOcTreeNode* child = node->Child(pos);
        if (child == nullptr) {
          if (!node->HasChildren() && !just_created) {  // pruned leaf: eight children with its data
            for (unsigned c = 0; c < 8; ++c) node->NewChild(c)->copyData(*node);
            created_nodes += 8;
            child = node->Child(pos);
            just_created = false;
          } else {
            child = node->NewChild(pos);
            ++created_nodes;
            just_created = true;
          }
        } else {
          just_created = false;
        }
        node = child;
      }
      if (node != nullptr && (just_created || !((log_odds >= 0 && node->getLogOdds() >= clamping_thres_max) ||
                                                (log_odds <= 0 && node->getLogOdds() <= clamping_thres_min))))
        updateNodeLogOdds(node, log_odds);
    }
    return created_nodes;
  }

  std::array<std::vector<octomap::OcTreeKey>, 8> octant_keys_;  // UpdateLazyParallel's, kept between scans
};

// A ColorOcTree whose leaves can be created at any depth (to copy pruned leaves as they are).
class OctreeColorExport : public octomap::ColorOcTree {
 public:
  explicit OctreeColorExport(double resolution) : octomap::ColorOcTree(resolution) {}
  octomap::ColorOcTreeNode* NodeAt(const octomap::OcTreeKey& key, unsigned depth) {
    if (root == nullptr) {
      root = new octomap::ColorOcTreeNode();
      ++tree_size;
    }
    octomap::ColorOcTreeNode* node = root;
    for (unsigned d = 0; d < depth; ++d) {
      const unsigned pos = octomap::computeChildIdx(key, static_cast<int>(tree_depth - 1 - d));
      if (!nodeChildExists(node, pos)) createNodeChild(node, pos);
      node = getNodeChild(node, pos);
    }
    return node;
  }
};

// Packed key: x | y << 16 | z << 32.
uint64_t OctreePackKey(const octomap::OcTreeKey& k) {
  return static_cast<uint64_t>(k[0]) | (static_cast<uint64_t>(k[1]) << 16) | (static_cast<uint64_t>(k[2]) << 32);
}
octomap::OcTreeKey OctreeUnpackKey(uint64_t p) {
  return octomap::OcTreeKey(static_cast<uint16_t>(p & 0xFFFF), static_cast<uint16_t>((p >> 16) & 0xFFFF),
                            static_cast<uint16_t>((p >> 32) & 0xFFFF));
}

// A bitmap buffer kept between scans (no allocation and page faults per scan); `clean` when all
// its words are zero (Keys(..., clear) zeroes the words it reads, so no memset per scan).
struct OctreeBitmapBuffer {
  std::vector<uint64_t> words;
  bool clean = true;
};

// Deduplicated cell set of one scan: a bitmap over the scan's key box (thread-safe Insert) in a
// caller's buffer, or, when the box is too large for a bitmap, not used (the caller sorts keys
// instead). Keys() come out in a fixed order.
class OctreeScanCellSet {
 public:
  OctreeScanCellSet(const std::array<int, 3>& lo, const std::array<int, 3>& hi, OctreeBitmapBuffer* buffer)
      : lo_(lo), buffer_(buffer) {
    for (int i = 0; i < 3; ++i) n_[i] = static_cast<uint64_t>(hi[i] - lo[i] + 1);
    const uint64_t bits = n_[0] * n_[1] * n_[2];
    use_bitmap_ = bits <= (uint64_t{1} << 31);
    if (!use_bitmap_) return;
    num_words_ = static_cast<size_t>((bits + 63) / 64);
    std::vector<uint64_t>& words = buffer->words;
    if (!buffer->clean) std::fill(words.begin(), words.end(), uint64_t{0});
    if (words.size() < num_words_) words.resize(num_words_, 0);
    buffer->clean = false;
    words_ = words.data();
  }
  bool use_bitmap() const { return use_bitmap_; }
  // Bitmap mode only: marks the cell; true when it was not marked yet.
  bool Insert(const octomap::OcTreeKey& k) { return InsertIndex(Index(k)); }
  // The same by the cell's index (Index(k); a step along axis a moves it by Stride(a)). A marked
  // cell is seen by a plain load, without the locked read-modify-write.
  bool InsertIndex(uint64_t i) {
    uint64_t* word = words_ + (i >> 6);
    const uint64_t bit = uint64_t{1} << (i & 63);
    if ((__atomic_load_n(word, __ATOMIC_RELAXED) & bit) != 0) return false;
    return (__atomic_fetch_or(word, bit, __ATOMIC_RELAXED) & bit) == 0;
  }
  uint64_t Index(const octomap::OcTreeKey& k) const {
    return (static_cast<uint64_t>(k[2] - lo_[2]) * n_[1] + static_cast<uint64_t>(k[1] - lo_[1])) * n_[0] +
           static_cast<uint64_t>(k[0] - lo_[0]);
  }
  int64_t Stride(int axis) const {
    return axis == 0 ? 1 : static_cast<int64_t>(axis == 1 ? n_[0] : n_[0] * n_[1]);
  }
  // Marked cells in index order (z, then y, then x), skipping those `exclude` contains, into
  // *keys. clear: zeroes this set's (and exclude's) words on the way (the set is empty after).
  void Keys(OctreeScanCellSet* exclude, std::vector<octomap::OcTreeKey>* keys, bool clear) {
    std::vector<octomap::OcTreeKey>& out = *keys;
    out.clear();
    for (size_t w = 0; w < num_words_; ++w) {
      uint64_t bits = words_[w];
      if (clear && bits != 0) words_[w] = 0;
      if (exclude != nullptr) {
        const uint64_t excluded = exclude->words_[w];
        if (clear && excluded != 0) exclude->words_[w] = 0;
        bits &= ~excluded;
      }
      while (bits != 0) {
        const int b = __builtin_ctzll(bits);
        bits &= bits - 1;
        const uint64_t i = w * 64 + static_cast<uint64_t>(b);
        out.emplace_back(static_cast<uint16_t>(lo_[0] + i % n_[0]), static_cast<uint16_t>(lo_[1] + (i / n_[0]) % n_[1]),
                         static_cast<uint16_t>(lo_[2] + i / (n_[0] * n_[1])));
      }
    }
    if (clear) {
      buffer_->clean = true;
      if (exclude != nullptr) exclude->buffer_->clean = true;
    }
  }

 private:
  std::array<int, 3> lo_;
  OctreeBitmapBuffer* buffer_;
  std::array<uint64_t, 3> n_{};
  bool use_bitmap_ = false;
  uint64_t* words_ = nullptr;
  size_t num_words_ = 0;
};

// DDA visitors: Start(key) for the first cell, Step(axis, +-1) for each following one.
// Packed keys into a vector (the large-box case).
struct OctreeKeyListVisitor {
  std::vector<uint64_t>* sink;
  octomap::OcTreeKey key;
  void Start(const octomap::OcTreeKey& k) {
    key = k;
    sink->push_back(OctreePackKey(key));
  }
  void Step(int axis, int step) {
    key[axis] = static_cast<uint16_t>(key[axis] + step);
    sink->push_back(OctreePackKey(key));
  }
};
// Marks the cells in a bitmap, moving the cell's index by the axis' stride.
struct OctreeBitmapVisitor {
  OctreeScanCellSet* set;
  std::array<int64_t, 3> stride;
  uint64_t index = 0;
  void Start(const octomap::OcTreeKey& k) {
    index = set->Index(k);
    set->InsertIndex(index);
  }
  void Step(int axis, int step) {
    index = static_cast<uint64_t>(static_cast<int64_t>(index) + step * stride[axis]);
    set->InsertIndex(index);
  }
};

// One ray of the integer 3D DDA from `origin` to the centre of cell `target`: the origin's cell
// first, then Advance() gives the axis of each next cell until the cell before the target. Its
// state is scalars (kept in registers): the step choice is a chain of compares and selects.
struct OctreeDdaRay {
  double tx, ty, tz;  // the ray parameter at the next cell border along each axis
  double dx, dy, dz;  // the parameter across one cell
  int lx, ly, lz;     // steps still to take along each axis
  int remaining;      // cells still to visit (the target excluded) + 1

  OctreeDdaRay(const SemanticOcTree& tree, const octomap::OcTreeKey& start, const Eigen::Vector3d& origin,
               const octomap::OcTreeKey& target, std::array<int, 3>* step) {
    const double res = tree.getResolution();
    const Eigen::Vector3d end(tree.keyToCoord(target[0]), tree.keyToCoord(target[1]), tree.keyToCoord(target[2]));
    const Eigen::Vector3d dir = end - origin;
    double t_max[3], t_delta[3];
    int left[3];
    remaining = 0;
    for (int i = 0; i < 3; ++i) {
      const int diff = static_cast<int>(target[i]) - static_cast<int>(start[i]);
      left[i] = std::abs(diff);
      remaining += left[i];
      (*step)[i] = diff > 0 ? 1 : (diff < 0 ? -1 : 0);
      if ((*step)[i] == 0 || dir[i] == 0.0) {
        t_max[i] = t_delta[i] = std::numeric_limits<double>::infinity();
        continue;
      }
      const double border = tree.keyToCoord(start[i]) + (*step)[i] * 0.5 * res;
      t_max[i] = (border - origin[i]) / dir[i];
      t_delta[i] = res / std::abs(dir[i]);
    }
    tx = t_max[0], ty = t_max[1], tz = t_max[2];
    dx = t_delta[0], dy = t_delta[1], dz = t_delta[2];
    lx = left[0], ly = left[1], lz = left[2];
  }
  // Exactly |dx| + |dy| + |dz| steps reach the target: the last one is not visited.
  bool More() const { return remaining > 1; }
  // The axis of the next step: the smallest border parameter (x if t_x < t_y and t_x < t_z, else
  // y if t_y < t_z, else z), never past the target on an axis (float ties: the last axis with
  // steps left).
  int Advance() {
    const bool x_below_y = tx < ty;
    const double t_xy = x_below_y ? tx : ty;
    int dim = t_xy < tz ? (x_below_y ? 0 : 1) : 2;
    if ((dim == 0 ? lx : (dim == 1 ? ly : lz)) == 0) dim = lz != 0 ? 2 : (ly != 0 ? 1 : 0);
    tx += dim == 0 ? dx : 0.0;  // + 0.0 leaves a value as it is
    ty += dim == 1 ? dy : 0.0;
    tz += dim == 2 ? dz : 0.0;
    lx -= dim == 0 ? 1 : 0;
    ly -= dim == 1 ? 1 : 0;
    lz -= dim == 2 ? 1 : 0;
    --remaining;
    return dim;
  }
};

// Visits the cells of the DDA ray from `origin` to the centre of cell `target` (the origin's cell
// included, the target's excluded): visitor.Start(start), then visitor.Step(axis, step).
template <typename Visitor>
void OctreeTraverseKeys(const SemanticOcTree& tree, const octomap::OcTreeKey& start, const Eigen::Vector3d& origin,
                        const octomap::OcTreeKey& target, Visitor& visitor) {
  if (start == target) return;
  std::array<int, 3> step{};
  OctreeDdaRay ray(tree, start, origin, target, &step);
  visitor.Start(start);
  while (ray.More()) {
    const int dim = ray.Advance();
    visitor.Step(dim, step[dim]);
  }
}

// The DDA rays to targets[begin, end) marked in `set`, two rays at a time (the step choice is a
// dependency chain: two independent rays overlap in the core). The same cells as
// OctreeTraverseKeys with an OctreeBitmapVisitor.
void OctreeMarkRays(const SemanticOcTree& tree, const octomap::OcTreeKey& start, const Eigen::Vector3d& origin,
                    const std::vector<uint64_t>& targets, size_t begin, size_t end, OctreeScanCellSet* set) {
  const std::array<int64_t, 3> stride{set->Stride(0), set->Stride(1), set->Stride(2)};
  const uint64_t start_index = set->Index(start);
  size_t t = begin;
  for (; t + 1 < end; t += 2) {
    const octomap::OcTreeKey ka = OctreeUnpackKey(targets[t]), kb = OctreeUnpackKey(targets[t + 1]);
    std::array<int, 3> step_a{}, step_b{};
    OctreeDdaRay a(tree, start, origin, ka, &step_a), b(tree, start, origin, kb, &step_b);
    const std::array<int64_t, 3> move_a{step_a[0] * stride[0], step_a[1] * stride[1], step_a[2] * stride[2]};
    const std::array<int64_t, 3> move_b{step_b[0] * stride[0], step_b[1] * stride[1], step_b[2] * stride[2]};
    int64_t ia = static_cast<int64_t>(start_index), ib = ia;
    set->InsertIndex(start_index);  // the targets differ: one ray at least leaves the start cell
    while (a.More() && b.More()) {
      ia += move_a[a.Advance()];
      ib += move_b[b.Advance()];
      set->InsertIndex(static_cast<uint64_t>(ia));
      set->InsertIndex(static_cast<uint64_t>(ib));
    }
    while (a.More()) set->InsertIndex(static_cast<uint64_t>(ia += move_a[a.Advance()]));
    while (b.More()) set->InsertIndex(static_cast<uint64_t>(ib += move_b[b.Advance()]));
  }
  if (t < end) {
    OctreeBitmapVisitor visitor{set, stride};
    OctreeTraverseKeys(tree, start, origin, OctreeUnpackKey(targets[t]), visitor);
  }
}

}  // namespace

const char* OctreeInsertModeName(OctreeInsertMode mode) {
  return mode == OctreeInsertMode::kCompatible ? "compatible" : "fast";
}

Expected<OctreeInsertMode> ParseOctreeInsertMode(const std::string& name) {
  if (name == "compatible") return OctreeInsertMode::kCompatible;
  if (name == "fast") return OctreeInsertMode::kFast;
  return InvalidArgument(fmt::format("unknown octree insertion mode '{}' (expected compatible or fast)", name));
}

Status OctreeOptions::Check() const {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m))
    return InvalidArgument(fmt::format("--resolution_m must be > 0, got {}", resolution_m));
  if (!(min_depth_m >= 0.0) || !(max_depth_m > min_depth_m))
    return InvalidArgument(
        fmt::format("depth range must satisfy 0 <= --min_depth_m < --max_depth_m, got [{}, {}]", min_depth_m, max_depth_m));
  if (std::isnan(max_range_m)) return InvalidArgument("--max_range_m must be a number (<= 0: no limit)");
  auto prob_ok = [](double p) { return p > 0.0 && p < 1.0; };
  if (!prob_ok(prob_hit) || !prob_ok(prob_miss) || !(prob_hit > 0.5) || !(prob_miss < 0.5))
    return InvalidArgument(
        fmt::format("sensor model needs 0.5 < prob_hit < 1 and 0 < prob_miss < 0.5, got {} and {}", prob_hit, prob_miss));
  if (!prob_ok(clamping_min) || !prob_ok(clamping_max) || !(clamping_min < clamping_max) ||
      !(occupancy_threshold > clamping_min && occupancy_threshold < clamping_max))
    return InvalidArgument(fmt::format("clamping needs 0 < min ({}) < occupancy threshold ({}) < max ({}) < 1",
                                       clamping_min, occupancy_threshold, clamping_max));
  if (num_threads < 0) return InvalidArgument(fmt::format("--threads must be >= 0, got {}", num_threads));
  return Status::Ok();
}

namespace {

// Ray ends: the point, or (beyond max range) the point at max range on its ray, with its key.
struct OctreeRayEndKey {
  octomap::OcTreeKey key;
  bool occupied = false;
};

}  // namespace

struct SemanticOctree::Impl {
  explicit Impl(const OctreeOptions& o) : tree(o.resolution_m) {
    tree.setProbHit(o.prob_hit);
    tree.setProbMiss(o.prob_miss);
    tree.setClampingThresMin(o.clamping_min);
    tree.setClampingThresMax(o.clamping_max);
    tree.setOccupancyThres(o.occupancy_threshold);
  }
  SemanticOcTree tree;

  // One scan's deduplicated updates: free cells (occupied ones removed) and occupied cells with
  // the indices (into the scan's points) of the points in each.
  struct ScanUpdate {
    std::vector<octomap::OcTreeKey> free;
    std::vector<std::pair<uint64_t, uint32_t>> occupied;  // (packed key, point index), sorted
    size_t rays = 0;
  };
  // with_points: occupied lists every (cell, point) pair (for the attributes), else one entry per cell.
  const ScanUpdate& Compute(const OctreeOptions& o, const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& origin,
                     bool with_points);
  void Apply(const ScanUpdate& u);

  // Kept between scans (no allocation and page faults per scan): the update Compute returns, the
  // bitmaps (occupied, free and ray-end cells) and the per-point ray ends.
  ScanUpdate update;
  std::array<OctreeBitmapBuffer, 3> scratch;
  std::vector<octomap::point3d> scratch_ends;
  std::vector<OctreeRayEndKey> scratch_end_keys;
  std::vector<char> scratch_end_ok;
  std::vector<octomap::OcTreeKey> scratch_keys;
  std::vector<uint64_t> scratch_targets;
};


const SemanticOctree::Impl::ScanUpdate& SemanticOctree::Impl::Compute(const OctreeOptions& o,
                                                               const std::vector<Eigen::Vector3f>& points,
                                                               const Eigen::Vector3f& origin, bool with_points) {
  ScanUpdate& u = update;
  u.free.clear();
  u.occupied.clear();
  u.rays = 0;
  const octomap::point3d org(origin.x(), origin.y(), origin.z());
  octomap::OcTreeKey origin_key;
  if (!tree.coordToKeyChecked(org, origin_key)) return u;
  std::vector<octomap::point3d>& ends = scratch_ends;
  std::vector<OctreeRayEndKey>& end_keys = scratch_end_keys;
  std::vector<char>& end_ok = scratch_end_ok;
  ends.resize(points.size());
  end_keys.resize(points.size());
  end_ok.assign(points.size(), 0);
  std::array<int, 3> lo{origin_key[0], origin_key[1], origin_key[2]}, hi = lo;
  for (size_t i = 0; i < points.size(); ++i) {
    const octomap::point3d p(points[i].x(), points[i].y(), points[i].z());
    const bool in_range = o.max_range_m <= 0.0 || (p - org).norm() <= o.max_range_m;
    ends[i] = in_range ? p : org + (p - org).normalized() * static_cast<float>(o.max_range_m);
    end_keys[i].occupied = in_range;
    if (!tree.coordToKeyChecked(ends[i], end_keys[i].key)) continue;
    end_ok[i] = 1;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min<int>(lo[a], end_keys[i].key[a]);
      hi[a] = std::max<int>(hi[a], end_keys[i].key[a]);
    }
  }
  OctreeScanCellSet occupied_set(lo, hi, &scratch[0]), free_set(lo, hi, &scratch[1]);
  std::vector<uint64_t> free_sorted;  // when the box is too large for bitmaps
  const bool bitmap = free_set.use_bitmap();
  for (size_t i = 0; i < points.size(); ++i) {
    if (!end_ok[i] || !end_keys[i].occupied) continue;
    if (bitmap) occupied_set.Insert(end_keys[i].key);
    if (with_points || !bitmap) u.occupied.emplace_back(OctreePackKey(end_keys[i].key), static_cast<uint32_t>(i));
  }
  if (with_points || !bitmap) {
    std::sort(u.occupied.begin(), u.occupied.end());
  } else {  // one entry per cell, in bitmap order (no sort needed)
    occupied_set.Keys(nullptr, &scratch_keys, /*clear=*/false);  // cleared with the free set's below
    for (const octomap::OcTreeKey& k : scratch_keys) u.occupied.emplace_back(OctreePackKey(k), 0u);
  }
  auto add_free = [&](const octomap::OcTreeKey& k, std::vector<uint64_t>* sink) {
    if (bitmap) {
      free_set.Insert(k);
    } else {
      sink->push_back(OctreePackKey(k));
    }
  };
  if (o.mode == OctreeInsertMode::kCompatible) {
    octomap::KeyRay ray;
    for (size_t i = 0; i < points.size(); ++i) {
      if (!tree.computeRayKeys(org, ends[i], ray)) continue;
      ++u.rays;
      for (const octomap::OcTreeKey& k : ray) add_free(k, &free_sorted);
    }
  } else {
    // One ray per distinct end cell, to its centre.
    std::vector<uint64_t>& targets = scratch_targets;
    targets.clear();
    if (bitmap) {
      OctreeScanCellSet end_set(lo, hi, &scratch[2]);
      for (size_t i = 0; i < points.size(); ++i)
        if (end_ok[i]) end_set.Insert(end_keys[i].key);
      end_set.Keys(nullptr, &scratch_keys, /*clear=*/true);
      for (const octomap::OcTreeKey& k : scratch_keys) targets.push_back(OctreePackKey(k));
    } else {
      for (size_t i = 0; i < points.size(); ++i)
        if (end_ok[i]) targets.push_back(OctreePackKey(end_keys[i].key));
      std::sort(targets.begin(), targets.end());
      targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
    }
    u.rays = targets.size();
    const Eigen::Vector3d origin_d = origin.cast<double>();
    tbb::combinable<std::vector<uint64_t>> local;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, targets.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
      if (bitmap) {
        OctreeMarkRays(tree, origin_key, origin_d, targets, r.begin(), r.end(), &free_set);
      } else {
        OctreeKeyListVisitor visitor{&local.local(), {}};
        for (size_t t = r.begin(); t != r.end(); ++t)
          OctreeTraverseKeys(tree, origin_key, origin_d, OctreeUnpackKey(targets[t]), visitor);
      }
    });
    local.combine_each([&](const std::vector<uint64_t>& v) { free_sorted.insert(free_sorted.end(), v.begin(), v.end()); });
  }
  if (bitmap) {
    free_set.Keys(&occupied_set, &u.free, /*clear=*/true);
  } else {
    std::sort(free_sorted.begin(), free_sorted.end());
    free_sorted.erase(std::unique(free_sorted.begin(), free_sorted.end()), free_sorted.end());
    size_t j = 0;
    for (uint64_t f : free_sorted) {
      while (j < u.occupied.size() && u.occupied[j].first < f) ++j;
      if (j < u.occupied.size() && u.occupied[j].first == f) continue;
      u.free.push_back(OctreeUnpackKey(f));
    }
  }
  return u;
}

void SemanticOctree::Impl::Apply(const ScanUpdate& u) {
  tree.UpdateLazyParallel(u.free, tree.getProbMissLog());
  for (size_t i = 0; i < u.occupied.size(); ++i)
    if (i == 0 || u.occupied[i].first != u.occupied[i - 1].first)
      tree.updateNode(OctreeUnpackKey(u.occupied[i].first), true, true);
  tree.updateInnerOccupancy();
}

SemanticOctree::SemanticOctree(const OctreeOptions& options, const SemanticOptions& semantic)
    : options_(options), semantic_(semantic) {
  SEMSLAM_CHECK(options.Check().ok());
  impl_ = std::make_unique<Impl>(options);
}
SemanticOctree::~SemanticOctree() = default;
SemanticOctree::SemanticOctree(SemanticOctree&&) noexcept = default;
SemanticOctree& SemanticOctree::operator=(SemanticOctree&&) noexcept = default;

Expected<SemanticOctree::ScanPoints> SemanticOctree::PointsOf(const FrameInput& in) const {
  if (in.depth == nullptr || in.depth->empty()) return InvalidArgument("octree insertion: the frame has no depth image");
  const DepthImage& depth = *in.depth;
  if (in.camera.width != depth.width() || in.camera.height != depth.height())
    return InvalidArgument(fmt::format("octree insertion: depth image {}x{} does not match the camera {}x{}",
                                       depth.width(), depth.height(), in.camera.width, in.camera.height));
  if (in.labels != nullptr && (in.labels->width() != depth.width() || in.labels->height() != depth.height()))
    return InvalidArgument(fmt::format("octree insertion: label image {}x{} does not match the depth image {}x{}",
                                       in.labels->width(), in.labels->height(), depth.width(), depth.height()));
  std::vector<float> filtered(depth.num_pixels());
  const DepthFilterCounts counts =
      FilterDepth(depth, in.labels, options_.min_depth_m, options_.max_depth_m, options_.skip_classes, filtered.data());
  ScanPoints scan;
  scan.skipped = counts.skipped;
  scan.points.reserve(counts.valid);
  scan.pixels.reserve(counts.valid);
  const Eigen::Matrix3d r = in.world_from_cam.rotation.toRotationMatrix();
  const Eigen::Vector3d t = in.world_from_cam.translation;
  scan.origin = t.cast<float>();
  for (int y = 0; y < depth.height(); ++y)
    for (int x = 0; x < depth.width(); ++x) {
      const size_t i = static_cast<size_t>(y) * depth.width() + x;
      if (filtered[i] <= 0.0f) continue;
      const auto p = in.camera.Backproject(Eigen::Vector2d(x, y), filtered[i]);
      if (!p) continue;
      scan.points.push_back((r * *p + t).cast<float>());
      scan.pixels.push_back(static_cast<uint32_t>(i));
    }
  return scan;
}

OctreeInsertStats SemanticOctree::InsertPoints(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& origin) {
  std::unique_ptr<tbb::global_control> threads;
  if (options_.num_threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    static_cast<size_t>(options_.num_threads));
  const Impl::ScanUpdate& u = impl_->Compute(options_, points, origin, false);
  impl_->Apply(u);
  OctreeInsertStats stats;
  stats.points = points.size();
  stats.rays = u.rays;
  stats.free_updates = u.free.size();
  for (size_t i = 0; i < u.occupied.size(); ++i)
    stats.occupied_updates += (i == 0 || u.occupied[i].first != u.occupied[i - 1].first) ? 1 : 0;
  return stats;
}

namespace {

// The colour and the label measurement of one occupied cell from the scan's points in it: the
// mean colour, and the most frequent label with its mean confidence (one measurement per cell and
// scan, as the free/occupied update), or the first such pixel's distribution.
void OctreeFuseCellAttributes(const FrameInput& in, const SemanticOptions& semantic,
                              const std::vector<uint32_t>& pixels, SemanticOcTreeNode* node) {
  if (in.color != nullptr && !in.color->empty() && in.color->width() == in.depth->width() &&
      in.color->height() == in.depth->height()) {
    std::array<uint32_t, 3> sum{0, 0, 0};
    for (uint32_t px : pixels)
      for (int c = 0; c < 3; ++c) sum[c] += in.color->data()[static_cast<size_t>(px) * in.color->channels() + c];
    const uint32_t w = node->color_weight;
    for (int c = 0; c < 3; ++c) {
      const uint32_t mean = (sum[c] + static_cast<uint32_t>(pixels.size()) / 2) / static_cast<uint32_t>(pixels.size());
      node->rgb[c] = static_cast<uint8_t>((node->rgb[c] * w + mean + (w + 1) / 2) / (w + 1));
    }
    node->color_weight = static_cast<uint8_t>(std::min<uint32_t>(w + 1, 255));
  }
  if (in.labels == nullptr) return;
  std::map<uint16_t, std::pair<size_t, double>> votes;  // label -> (pixels, confidence sum)
  for (uint32_t px : pixels) {
    const uint16_t l = in.labels->data()[px];
    if (semantic.ignore_label_zero && l == 0) continue;
    auto& v = votes[l];
    ++v.first;
    v.second += in.confidence != nullptr ? in.confidence->data()[px] : semantic.measurement_probability;
  }
  if (votes.empty()) return;
  auto best = votes.begin();
  for (auto it = votes.begin(); it != votes.end(); ++it)
    if (it->second.first > best->second.first) best = it;
  if (in.distributions != nullptr && !in.distributions->empty()) {
    for (uint32_t px : pixels)
      if (in.labels->data()[px] == best->first) {
        FuseDistribution(semantic, in.distributions->entries.data() + static_cast<size_t>(px) * in.distributions->k,
                         in.distributions->k, &node->semantic);
        return;
      }
  }
  const float confidence = static_cast<float>(best->second.second / static_cast<double>(best->second.first));
  FuseLabel(semantic, best->first, ClampMeasurementProbability(semantic, confidence), &node->semantic);
}

}  // namespace

Expected<OctreeInsertStats> SemanticOctree::Insert(const FrameInput& in) {
  SEMSLAM_ASSIGN_OR_RETURN(ScanPoints scan, PointsOf(in));
  std::unique_ptr<tbb::global_control> threads;
  if (options_.num_threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    static_cast<size_t>(options_.num_threads));
  const Impl::ScanUpdate& u = impl_->Compute(options_, scan.points, scan.origin, true);
  impl_->tree.UpdateLazyParallel(u.free, impl_->tree.getProbMissLog());
  OctreeInsertStats stats;
  stats.points = scan.points.size();
  stats.rays = u.rays;
  stats.free_updates = u.free.size();
  std::vector<uint32_t> pixels;
  for (size_t i = 0; i < u.occupied.size();) {
    size_t j = i;
    pixels.clear();
    for (; j < u.occupied.size() && u.occupied[j].first == u.occupied[i].first; ++j)
      pixels.push_back(scan.pixels[u.occupied[j].second]);
    SemanticOcTreeNode* node = impl_->tree.updateNode(OctreeUnpackKey(u.occupied[i].first), true, true);
    if (node != nullptr) OctreeFuseCellAttributes(in, semantic_, pixels, node);
    ++stats.occupied_updates;
    i = j;
  }
  impl_->tree.updateInnerOccupancy();
  return stats;
}

void SemanticOctree::Prune() { impl_->tree.prune(); }

OctreeCellState SemanticOctree::StateAt(const Eigen::Vector3d& p) const {
  const SemanticOcTreeNode* node = impl_->tree.search(p.x(), p.y(), p.z());
  if (node == nullptr) return OctreeCellState::kUnknown;
  return impl_->tree.isNodeOccupied(node) ? OctreeCellState::kOccupied : OctreeCellState::kFree;
}

LabelPosterior SemanticOctree::LabelAt(const Eigen::Vector3d& p) const {
  const SemanticOcTreeNode* node = impl_->tree.search(p.x(), p.y(), p.z());
  if (node == nullptr || node->semantic.observations == 0) return {};
  return MostLikelyLabel(node->semantic, semantic_.num_classes);
}

bool SemanticOctree::CastRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range_m,
                             Eigen::Vector3d* hit) const {
  if (!(direction.norm() > 0.0)) return false;
  octomap::point3d end;
  const bool found = impl_->tree.castRay(octomap::point3d(origin.x(), origin.y(), origin.z()),
                                         octomap::point3d(direction.x(), direction.y(), direction.z()), end,
                                         /*ignoreUnknownCells=*/true, max_range_m > 0.0 ? max_range_m : -1.0);
  if (found && hit != nullptr) *hit = Eigen::Vector3d(end.x(), end.y(), end.z());
  return found;
}

SemanticOctree::CellCounts SemanticOctree::CountCells(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
  const SemanticOcTree& tree = impl_->tree;
  CellCounts counts;
  octomap::OcTreeKey klo, khi;
  if (!tree.coordToKeyChecked(octomap::point3d(lo.x(), lo.y(), lo.z()), klo) ||
      !tree.coordToKeyChecked(octomap::point3d(hi.x(), hi.y(), hi.z()), khi))
    return counts;
  // Cells whose centre lies in the box.
  std::array<int, 3> a{}, b{};
  for (int i = 0; i < 3; ++i) {
    a[i] = klo[i] + (tree.keyToCoord(klo[i]) < lo[i] ? 1 : 0);
    b[i] = khi[i] - (tree.keyToCoord(khi[i]) > hi[i] ? 1 : 0);
  }
  for (int z = a[2]; z <= b[2]; ++z)
    for (int y = a[1]; y <= b[1]; ++y)
      for (int x = a[0]; x <= b[0]; ++x) {
        const SemanticOcTreeNode* node = tree.search(
            octomap::OcTreeKey(static_cast<uint16_t>(x), static_cast<uint16_t>(y), static_cast<uint16_t>(z)));
        if (node == nullptr) {
          ++counts.unknown;
        } else if (tree.isNodeOccupied(node)) {
          ++counts.occupied;
        } else {
          ++counts.free;
        }
      }
  return counts;
}

void SemanticOctree::ForEachKnownCell(const std::function<void(const OctreeCellKey&, OctreeCellState)>& fn) const {
  const SemanticOcTree& tree = impl_->tree;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const OctreeCellState state = tree.isNodeOccupied(*it) ? OctreeCellState::kOccupied : OctreeCellState::kFree;
    const octomap::OcTreeKey base = it.getIndexKey();
    const int n = 1 << (tree.getTreeDepth() - it.getDepth());
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
          fn(OctreeCellKey{static_cast<uint16_t>(base[0] + x), static_cast<uint16_t>(base[1] + y),
                           static_cast<uint16_t>(base[2] + z)},
             state);
  }
}

std::vector<OctreeVoxel> SemanticOctree::OccupiedVoxels() const {
  std::vector<OctreeVoxel> out;
  const SemanticOcTree& tree = impl_->tree;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    OctreeVoxel v;
    const octomap::point3d c = it.getCoordinate();
    v.center = Eigen::Vector3d(c.x(), c.y(), c.z());
    v.size = it.getSize();
    v.probability = static_cast<float>(it->getOccupancy());
    v.color = it->rgb;
    if (it->semantic.observations > 0) {
      const LabelPosterior post = MostLikelyLabel(it->semantic, semantic_.num_classes);
      v.label = post.label;
      v.confidence = post.probability;
    }
    out.push_back(v);
  }
  return out;
}

size_t SemanticOctree::num_nodes() const { return impl_->tree.size(); }
size_t SemanticOctree::num_leaves() const { return impl_->tree.getNumLeafNodes(); }
size_t SemanticOctree::MemoryBytes() const { return impl_->tree.memoryUsage(); }

Status SemanticOctree::Save(const std::filesystem::path& path) const {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return IoError(fmt::format("{}: cannot open for writing", path.string()));
  if (!impl_->tree.write(out) || !out.flush())
    return IoError(fmt::format("{}: writing the octree failed", path.string()));
  return Status::Ok();
}

Expected<SemanticOctree> SemanticOctree::Load(const std::filesystem::path& path, const SemanticOptions& semantic) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(fmt::format("{}: cannot open the octree file", path.string()));
  std::string line, id;
  if (!std::getline(in, line) || line.rfind("# Octomap OcTree file", 0) != 0)
    return InvalidArgument(fmt::format("{}: not an OctoMap .ot file (first line '{}')", path.string(), line));
  double res = 0.0;
  bool data = false;
  while (!data && std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string token;
    ls >> token;
    if (token == "id") ls >> id;
    if (token == "res") ls >> res;
    data = token == "data";
  }
  if (!data || id != kOctreeTreeType || !(res > 0.0))
    return InvalidArgument(fmt::format("{}: expected an .ot file of tree type {} with a resolution, got id '{}' res {}",
                                       path.string(), kOctreeTreeType, id, res));
  OctreeOptions options;
  options.resolution_m = res;
  SemanticOctree map(options, semantic);
  map.impl_->tree.readData(in);
  if (!in) return InvalidArgument(fmt::format("{}: truncated octree data", path.string()));
  return map;
}

Status SemanticOctree::SaveSlice(const std::filesystem::path& pgm_path, const std::filesystem::path& yaml_path,
                                 double z_min_m, double z_max_m) const {
  const SemanticOcTree& tree = impl_->tree;
  if (!(z_max_m >= z_min_m)) return InvalidArgument(fmt::format("slice: z band [{}, {}] is empty", z_min_m, z_max_m));
  if (tree.size() == 0) return FailedPrecondition("slice: the map is empty");
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  octomap::OcTreeKey lo, hi, zlo, zhi;
  if (!tree.coordToKeyChecked(octomap::point3d(x0, y0, z_min_m), lo) ||
      !tree.coordToKeyChecked(octomap::point3d(x1, y1, z_max_m), hi) ||
      !tree.coordToKeyChecked(octomap::point3d(x0, y0, z_min_m), zlo) ||
      !tree.coordToKeyChecked(octomap::point3d(x0, y0, z_max_m), zhi))
    return InvalidArgument(fmt::format("slice: z band [{}, {}] is outside the octree's key range", z_min_m, z_max_m));
  const int w = hi[0] - lo[0] + 1, h = hi[1] - lo[1] + 1;
  std::string pgm = fmt::format("P5\n# semslam fuse_octree slice z [{}, {}] m\n{} {}\n255\n", z_min_m, z_max_m, w, h);
  const size_t header = pgm.size();
  pgm.resize(header + static_cast<size_t>(w) * h, static_cast<char>(205));
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      bool free = false, occupied = false;
      for (int z = zlo[2]; z <= zhi[2] && !occupied; ++z) {
        const SemanticOcTreeNode* node = tree.search(octomap::OcTreeKey(
            static_cast<uint16_t>(lo[0] + col), static_cast<uint16_t>(hi[1] - row), static_cast<uint16_t>(z)));
        if (node == nullptr) continue;
        (tree.isNodeOccupied(node) ? occupied : free) = true;
      }
      pgm[header + static_cast<size_t>(row) * w + col] = static_cast<char>(occupied ? 0 : (free ? 254 : 205));
    }
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(pgm_path, pgm));
  const double res = tree.getResolution();
  const std::string yaml = fmt::format(
      "image: {}\nresolution: {}\norigin: [{}, {}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
      pgm_path.filename().string(), res, tree.keyToCoord(lo[0]) - 0.5 * res, tree.keyToCoord(lo[1]) - 0.5 * res);
  return AtomicWriteString(yaml_path, yaml);
}

Status SemanticOctree::SaveColorTree(const std::filesystem::path& path, bool semantic_colors,
                                     const LabelSet& label_set) const {
  const SemanticOcTree& tree = impl_->tree;
  OctreeColorExport color(tree.getResolution());
  color.setProbHit(tree.getProbHit());
  color.setProbMiss(tree.getProbMiss());
  color.setClampingThresMin(tree.getClampingThresMin());
  color.setClampingThresMax(tree.getClampingThresMax());
  color.setOccupancyThres(tree.getOccupancyThres());
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    octomap::ColorOcTreeNode* node = color.NodeAt(it.getIndexKey(), it.getDepth());
    node->setLogOdds(it->getLogOdds());
    std::array<uint8_t, 3> rgb = it->rgb;
    if (semantic_colors && it->semantic.observations > 0)
      rgb = label_set.Color(MostLikelyLabel(it->semantic, semantic_.num_classes).label);
    node->setColor(rgb[0], rgb[1], rgb[2]);
  }
  color.updateInnerOccupancy();
  if (!color.write(path.string())) return IoError(fmt::format("{}: writing the ColorOcTree failed", path.string()));
  return Status::Ok();
}

}  // namespace semslam::mapping
