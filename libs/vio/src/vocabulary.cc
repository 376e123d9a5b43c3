// Vocabulary tree over ORB descriptors (DBoW2's model): hierarchical k-means++ in Hamming space
// with majority-bit centroids, tf-idf leaf weights, and its bounded binary file format.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <memory>
#include <numeric>
#include <random>

#include "semslam/core/file_util.h"
#include "semslam/vio/loop_closure.h"

namespace semslam::vio {

int HammingDistance(const OrbDescriptor& a, const OrbDescriptor& b) {
  int d = 0;
  for (int i = 0; i < 32; i += 8) {
    uint64_t x, y;
    std::memcpy(&x, a.data() + i, 8);
    std::memcpy(&y, b.data() + i, 8);
    d += __builtin_popcountll(x ^ y);
  }
  return d;
}

double BowScore(const BowVector& a, const BowVector& b) {
  double s = 0;
  auto ia = a.begin(), ib = b.begin();
  while (ia != a.end() && ib != b.end()) {
    if (ia->first < ib->first) {
      ++ia;
    } else if (ib->first < ia->first) {
      ++ib;
    } else {
      s += std::abs(ia->second - ib->second) - std::abs(ia->second) - std::abs(ib->second);
      ++ia;
      ++ib;
    }
  }
  return -0.5 * s;
}

Status VocabularyOptions::Check() const {
  if (branching < 2 || branching > 255) return InvalidArgument("vocabulary branching must be in [2, 255]");
  if (levels < 1 || levels > 8) return InvalidArgument("vocabulary levels must be in [1, 8]");
  if (kmeans_iterations < 1) return InvalidArgument("vocabulary kmeans_iterations must be >= 1");
  return Status::Ok();
}

namespace {

constexpr char kVocabularyMagic[8] = {'S', 'S', 'V', 'O', 'C', 'A', 'B', '1'};
constexpr size_t kVocabularyHeaderBytes = 8 + 3 * 4;
constexpr size_t kVocabularyNodeBytes = 1 + 32 + 4;

// Majority bit of each of the 256 bits over the descriptors `members` of `all`.
OrbDescriptor VocabularyMajority(const std::vector<OrbDescriptor>& all, const std::vector<uint32_t>& members) {
  std::array<uint32_t, 256> ones{};
  for (uint32_t m : members)
    for (int byte = 0; byte < 32; ++byte)
      for (int bit = 0; bit < 8; ++bit) ones[byte * 8 + bit] += (all[m][byte] >> bit) & 1u;
  OrbDescriptor c{};
  for (int i = 0; i < 256; ++i)
    if (2 * ones[i] > members.size()) c[i / 8] |= static_cast<uint8_t>(1u << (i % 8));
  return c;
}

// k-means++ seeding then Lloyd iterations; returns the non-empty clusters' member lists and centres.
void VocabularyKMeans(const std::vector<OrbDescriptor>& all, const std::vector<uint32_t>& members, int k,
                      int iterations, std::mt19937_64* rng, std::vector<OrbDescriptor>* centers,
                      std::vector<std::vector<uint32_t>>* clusters) {
  centers->clear();
  std::uniform_int_distribution<size_t> pick(0, members.size() - 1);
  centers->push_back(all[members[pick(*rng)]]);
  std::vector<double> d2(members.size());
  while (static_cast<int>(centers->size()) < k) {
    double sum = 0;
    for (size_t i = 0; i < members.size(); ++i) {
      int best = 257;
      for (const OrbDescriptor& c : *centers) best = std::min(best, HammingDistance(all[members[i]], c));
      d2[i] = static_cast<double>(best) * best;
      sum += d2[i];
    }
    if (!(sum > 0)) break;  // every descriptor equals a centre
    std::uniform_real_distribution<double> u(0, sum);
    double r = u(*rng);
    size_t chosen = members.size() - 1;
    for (size_t i = 0; i < members.size(); ++i) {
      r -= d2[i];
      if (r <= 0 && d2[i] > 0) {
        chosen = i;
        break;
      }
    }
    centers->push_back(all[members[chosen]]);
  }
  std::vector<int> assign(members.size(), -1);
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    for (size_t i = 0; i < members.size(); ++i) {
      int best = 257, arg = 0;
      for (size_t c = 0; c < centers->size(); ++c) {
        const int d = HammingDistance(all[members[i]], (*centers)[c]);
        if (d < best) best = d, arg = static_cast<int>(c);
      }
      if (assign[i] != arg) changed = true;
      assign[i] = arg;
    }
    clusters->assign(centers->size(), {});
    for (size_t i = 0; i < members.size(); ++i) (*clusters)[assign[i]].push_back(members[i]);
    if (!changed && it > 0) break;
    for (size_t c = 0; c < centers->size(); ++c)
      if (!(*clusters)[c].empty()) (*centers)[c] = VocabularyMajority(all, (*clusters)[c]);
  }
  std::vector<OrbDescriptor> kept_centers;
  std::vector<std::vector<uint32_t>> kept;
  for (size_t c = 0; c < centers->size(); ++c)
    if (!(*clusters)[c].empty()) kept_centers.push_back((*centers)[c]), kept.push_back(std::move((*clusters)[c]));
  *centers = std::move(kept_centers);
  *clusters = std::move(kept);
}

// Training tree node before the BFS layout.
struct VocabularyTrainNode {
  OrbDescriptor descriptor{};
  std::vector<std::unique_ptr<VocabularyTrainNode>> children;
};

void VocabularyBuild(const std::vector<OrbDescriptor>& all, const std::vector<uint32_t>& members, int depth,
                     const VocabularyOptions& o, std::mt19937_64* rng, VocabularyTrainNode* node) {
  if (depth >= o.levels || members.size() < 2) return;
  std::vector<OrbDescriptor> centers;
  std::vector<std::vector<uint32_t>> clusters;
  if (static_cast<int>(members.size()) <= o.branching) {
    for (uint32_t m : members) centers.push_back(all[m]), clusters.push_back({m});
  } else {
    VocabularyKMeans(all, members, o.branching, o.kmeans_iterations, rng, &centers, &clusters);
  }
  if (centers.size() < 2) return;
  for (size_t c = 0; c < centers.size(); ++c) {
    auto child = std::make_unique<VocabularyTrainNode>();
    child->descriptor = centers[c];
    VocabularyBuild(all, clusters[c], depth + 1, o, rng, child.get());
    node->children.push_back(std::move(child));
  }
}

void VocabularyPutU32(std::string* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
}

uint32_t VocabularyGetU32(const std::string& in, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<uint8_t>(in[at + i])) << (8 * i);
  return v;
}

}  // namespace

Expected<Vocabulary> Vocabulary::Train(const std::vector<std::vector<OrbDescriptor>>& images,
                                       const VocabularyOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  std::vector<OrbDescriptor> all;
  for (const auto& image : images) all.insert(all.end(), image.begin(), image.end());
  if (all.size() < static_cast<size_t>(options.branching))
    return InvalidArgument("vocabulary training needs at least " + std::to_string(options.branching) +
                           " descriptors, got " + std::to_string(all.size()));
  std::vector<uint32_t> members(all.size());
  std::iota(members.begin(), members.end(), 0u);
  std::mt19937_64 rng(options.seed);
  VocabularyTrainNode root;
  VocabularyBuild(all, members, 0, options, &rng, &root);
  Vocabulary v;
  v.branching_ = options.branching;
  v.levels_ = options.levels;
  std::deque<const VocabularyTrainNode*> queue{&root};
  while (!queue.empty()) {
    const VocabularyTrainNode* n = queue.front();
    queue.pop_front();
    Node out;
    out.descriptor = n->descriptor;
    out.num_children = static_cast<uint8_t>(n->children.size());
    v.nodes_.push_back(out);
    for (const auto& c : n->children) queue.push_back(c.get());
  }
  SEMSLAM_RETURN_IF_ERROR(v.Link("trained vocabulary"));
  // idf = log(N / n_w); a word no training image contains gets log(N).
  std::vector<uint32_t> images_with(v.num_words_, 0);
  for (const auto& image : images) {
    std::vector<uint32_t> words;
    for (const OrbDescriptor& d : image) words.push_back(v.WordOf(d));
    std::sort(words.begin(), words.end());
    words.erase(std::unique(words.begin(), words.end()), words.end());
    for (uint32_t w : words) ++images_with[w];
  }
  const double n_images = static_cast<double>(images.size());
  for (Node& node : v.nodes_)
    if (node.num_children == 0)
      node.weight = static_cast<float>(std::log(n_images / std::max<uint32_t>(1, images_with[node.word])));
  return v;
}

Status Vocabulary::Link(const std::string& name) {
  std::vector<int> depth(nodes_.size(), 0);
  size_t next = 1;
  num_words_ = 0;
  word_node_.clear();
  for (size_t i = 0; i < nodes_.size(); ++i) {
    Node& n = nodes_[i];
    if (n.num_children > branching_)
      return InvalidArgument(name + ": node " + std::to_string(i) + " has " + std::to_string(n.num_children) +
                             " children, more than the branching factor " + std::to_string(branching_));
    if (n.num_children == 0) {
      if (i == 0) return InvalidArgument(name + ": the vocabulary has no words (root without children)");
      n.word = static_cast<uint32_t>(num_words_++);
      word_node_.push_back(static_cast<uint32_t>(i));
      continue;
    }
    if (depth[i] >= levels_)
      return InvalidArgument(name + ": node " + std::to_string(i) + " is deeper than " + std::to_string(levels_) +
                             " levels");
    if (next + n.num_children > nodes_.size())
      return InvalidArgument(name + ": node " + std::to_string(i) + "'s children run past the " +
                             std::to_string(nodes_.size()) + " nodes");
    n.first_child = static_cast<uint32_t>(next);
    for (size_t c = next; c < next + n.num_children; ++c) depth[c] = depth[i] + 1;
    next += n.num_children;
  }
  if (next != nodes_.size())
    return InvalidArgument(name + ": " + std::to_string(nodes_.size() - next) + " nodes are nobody's children");
  return Status::Ok();
}

uint32_t Vocabulary::WordOf(const OrbDescriptor& d) const {
  const Node* n = &nodes_[0];
  while (n->num_children > 0) {
    const Node* best = &nodes_[n->first_child];
    int best_d = HammingDistance(d, best->descriptor);
    for (uint32_t c = n->first_child + 1; c < n->first_child + n->num_children; ++c) {
      const int dist = HammingDistance(d, nodes_[c].descriptor);
      if (dist < best_d) best_d = dist, best = &nodes_[c];
    }
    n = best;
  }
  return n->word;
}

BowVector Vocabulary::Transform(const std::vector<OrbDescriptor>& descriptors) const {
  BowVector bow;
  if (nodes_.empty()) return bow;
  for (const OrbDescriptor& d : descriptors) {
    const uint32_t w = WordOf(d);
    bow[w] += 1.0f;
  }
  // tf-idf: count x idf; L1 normalization makes tf's 1/n irrelevant.
  double sum = 0;
  for (auto& [word, value] : bow) {
    value *= nodes_[word_node_[word]].weight;
    sum += value;
  }
  for (auto it = bow.begin(); it != bow.end();) {
    if (!(it->second > 0)) {
      it = bow.erase(it);
    } else {
      it->second = static_cast<float>(it->second / sum);
      ++it;
    }
  }
  return bow;
}

std::string Vocabulary::Serialize() const {
  std::string out(kVocabularyMagic, sizeof(kVocabularyMagic));
  VocabularyPutU32(&out, static_cast<uint32_t>(branching_));
  VocabularyPutU32(&out, static_cast<uint32_t>(levels_));
  VocabularyPutU32(&out, static_cast<uint32_t>(nodes_.size()));
  for (const Node& n : nodes_) {
    out.push_back(static_cast<char>(n.num_children));
    out.append(reinterpret_cast<const char*>(n.descriptor.data()), 32);
    uint32_t bits;
    std::memcpy(&bits, &n.weight, 4);
    VocabularyPutU32(&out, bits);
  }
  return out;
}

Status Vocabulary::Save(const std::filesystem::path& file) const { return AtomicWriteString(file, Serialize()); }

Expected<Vocabulary> Vocabulary::Parse(const std::string& bytes, const std::string& name) {
  if (bytes.size() < kVocabularyHeaderBytes)
    return InvalidArgument(name + ": vocabulary file is " + std::to_string(bytes.size()) +
                           " bytes, shorter than its header (" + std::to_string(kVocabularyHeaderBytes) + ")");
  if (std::memcmp(bytes.data(), kVocabularyMagic, sizeof(kVocabularyMagic)) != 0)
    return InvalidArgument(name + ": not a semslam vocabulary (magic SSVOCAB1 missing)");
  Vocabulary v;
  const uint32_t k = VocabularyGetU32(bytes, 8), levels = VocabularyGetU32(bytes, 12);
  const uint32_t num_nodes = VocabularyGetU32(bytes, 16);
  if (k < 2 || k > 255 || levels < 1 || levels > 8)
    return InvalidArgument(name + ": branching " + std::to_string(k) + " / levels " + std::to_string(levels) +
                           " out of range ([2, 255] / [1, 8])");
  const size_t left = bytes.size() - kVocabularyHeaderBytes;
  if (num_nodes < 2 || num_nodes > left / kVocabularyNodeBytes || left != num_nodes * kVocabularyNodeBytes)
    return InvalidArgument(name + ": " + std::to_string(num_nodes) + " nodes need " +
                           std::to_string(static_cast<uint64_t>(num_nodes) * kVocabularyNodeBytes) + " bytes, " +
                           std::to_string(left) + " left after the header");
  v.branching_ = static_cast<int>(k);
  v.levels_ = static_cast<int>(levels);
  v.nodes_.resize(num_nodes);
  size_t at = kVocabularyHeaderBytes;
  for (uint32_t i = 0; i < num_nodes; ++i, at += kVocabularyNodeBytes) {
    Node& n = v.nodes_[i];
    n.num_children = static_cast<uint8_t>(bytes[at]);
    std::memcpy(n.descriptor.data(), bytes.data() + at + 1, 32);
    const uint32_t bits = VocabularyGetU32(bytes, at + 33);
    std::memcpy(&n.weight, &bits, 4);
    if (!std::isfinite(n.weight) || n.weight < 0)
      return InvalidArgument(name + ": node " + std::to_string(i) + " has weight " + std::to_string(n.weight) +
                             " (must be finite and >= 0)");
  }
  SEMSLAM_RETURN_IF_ERROR(v.Link(name));
  return v;
}

Expected<Vocabulary> Vocabulary::Load(const std::filesystem::path& file) {
  SEMSLAM_ASSIGN_OR_RETURN(const std::string bytes, ReadFileToString(file));
  return Parse(bytes, file.string());
}

}  // namespace semslam::vio
