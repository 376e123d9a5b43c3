// Loop closure for vio_run (DBoW2 is the model): ORB descriptors on keyframes, a vocabulary tree
// over Hamming space (k-means++ with majority-bit centroids, tf-idf leaf weights, L1 score), a
// keyframe database with an inverted index, candidate retrieval with scores normalized by the
// score against the previous keyframe and temporal consistency, geometric verification by PnP
// RANSAC on the candidate's depth-backprojected points, and a keyframe pose graph (6-DoF, or
// 4-DoF x/y/z/yaw about gravity when gravity is known) optimized in Ceres after the run.
// OpenCV and Ceres stay in the .cc files.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::vio {

using OrbDescriptor = std::array<uint8_t, 32>;  // 256-bit ORB (rBRIEF)
int HammingDistance(const OrbDescriptor& a, const OrbDescriptor& b);

// Sparse bag-of-words vector: word id -> weight (tf-idf, L1-normalized).
using BowVector = std::map<uint32_t, float>;
// DBoW2's L1 score for L1-normalized vectors: 1 - |a - b|_1 / 2, in [0, 1].
double BowScore(const BowVector& a, const BowVector& b);

struct VocabularyOptions {
  int branching = 10;         // k
  int levels = 4;             // L (leaves: at most k^L words)
  int kmeans_iterations = 8;  // Lloyd iterations per node after k-means++ seeding
  uint64_t seed = 1;
  Status Check() const;
};

class Vocabulary {
 public:
  // Trains on the descriptors of each training image (one vector per image; idf = log(N / n_w)
  // with N images and n_w the images that contain word w).
  static Expected<Vocabulary> Train(const std::vector<std::vector<OrbDescriptor>>& images,
                                    const VocabularyOptions& options);
  // Binary file (docs/formats.md "Vocabulary"): every count is checked against the bytes left;
  // errors name the file.
  static Expected<Vocabulary> Load(const std::filesystem::path& file);
  static Expected<Vocabulary> Parse(const std::string& bytes, const std::string& name);
  Status Save(const std::filesystem::path& file) const;
  std::string Serialize() const;

  uint32_t WordOf(const OrbDescriptor& d) const;
  BowVector Transform(const std::vector<OrbDescriptor>& descriptors) const;
  size_t num_words() const { return num_words_; }
  size_t num_nodes() const { return nodes_.size(); }
  int branching() const { return branching_; }
  int levels() const { return levels_; }

 private:
  struct Node {
    OrbDescriptor descriptor{};
    uint32_t first_child = 0;
    uint8_t num_children = 0;  // 0: leaf (a word)
    uint32_t word = 0;         // leaves
    float weight = 0;          // leaves: idf
  };
  Status Link(const std::string& name);  // first_child / word from the BFS layout
  std::vector<Node> nodes_;              // BFS order, nodes_[0] = root
  std::vector<uint32_t> word_node_;      // word id -> node index
  size_t num_words_ = 0;
  int branching_ = 10, levels_ = 4;
};

// ORB features of one keyframe with the camera-frame 3D point of each (NaN without depth).
struct LoopFeatures {
  std::vector<Eigen::Vector2f> pixels;
  std::vector<OrbDescriptor> descriptors;
  std::vector<Eigen::Vector3d> points;  // camera frame, metres
};

struct OrbExtractionOptions {
  int max_features = 500;
  int pyramid_levels = 8;
  double scale_factor = 1.2;
  int fast_threshold = 20;
  Status Check() const;
};

// ORB keypoints and descriptors of `gray`; each keypoint back-projected with `depth` (registered
// to gray; may be empty) through `camera`. `mask` (optional, non-zero = usable).
LoopFeatures ExtractLoopFeatures(const GrayImage& gray, const DepthImage& depth, const Camera& camera,
                                 const OrbExtractionOptions& options, const GrayImage* mask = nullptr);

// Inverted index over keyframe bag-of-words vectors.
class KeyframeDatabase {
 public:
  explicit KeyframeDatabase(size_t num_words) : inverted_(num_words) {}
  size_t Add(const BowVector& bow);  // returns the entry id (0, 1, ...)
  struct Result {
    size_t id = 0;
    double score = 0;
  };
  // Entries with id < max_id by descending L1 score (at most max_results, score > 0).
  std::vector<Result> Query(const BowVector& bow, size_t max_id, size_t max_results) const;
  size_t size() const { return num_entries_; }

 private:
  struct Posting {
    uint32_t id;
    float weight;
  };
  std::vector<std::vector<Posting>> inverted_;  // word -> (entry, weight)
  size_t num_entries_ = 0;
  mutable std::vector<double> scratch_;
};

struct LoopDetectorOptions {
  OrbExtractionOptions orb;
  int min_keyframe_gap = 30;         // candidates at least this many keyframes older than the query
  double min_time_gap_s = 10.0;      // ... and this many seconds older
  double min_normalized_score = 0.3; // DBoW2 alpha: score / score(query, previous keyframe)
  double min_prior_score = 0.005;    // skip the query when score(query, previous) is below this
  int max_candidates = 5;            // verified per accepted query (best normalized scores)
  int consistency_queries = 2;       // consecutive queries whose best candidates agree
  int consistency_window = 4;        // agree = within this many keyframes of each other
  double match_ratio = 0.8;          // descriptor ratio test
  int max_match_distance = 64;       // Hamming bits
  double ransac_reprojection_px = 3.0;
  int ransac_iterations = 200;
  int min_inliers = 30;              // PnP inliers to accept a loop
  double min_inlier_ratio = 0.3;     // inliers / 3D-2D matches
  // 3D check with the query's depth: an inlier agrees when its matched point, moved by the PnP
  // pose, lies within depth_agreement_m + depth_agreement_rel x depth of the query's point.
  double depth_agreement_m = 0.02, depth_agreement_rel = 0.02;
  double min_depth_agreement = 0.7;  // fraction of the inliers with depth on both sides
  Status Check() const;
};

// The loop pose refined by the 3D-3D alignment (Umeyama) of the PnP inliers whose depths agree
// (LoopDetector's verification; exposed for tests): `pnp` when fewer than 6 pairs agree or the
// alignment keeps fewer than min_inliers of the inliers within ransac_reprojection_px.
struct LoopFeatures;
Rigid3d RefineLoopPoseWithDepth(const LoopFeatures& query, const LoopFeatures& match,
                                const std::vector<size_t>& query_of, const std::vector<size_t>& match_of,
                                const std::vector<int>& inliers, const Rigid3d& pnp, const Camera& camera,
                                const LoopDetectorOptions& options);

// LoopDetector's geometric verification of one pair of keyframes, for any two views: each query
// descriptor matched to the nearest depth-backed `match` feature (ratio test, distance cap), PnP
// RANSAC (EPnP) on the match's 3D points and LM refinement of the inliers, accepted with
// options.min_inliers inliers, options.min_inlier_ratio of the matches and the query's own depth
// agreeing at options.min_depth_agreement of the inliers; the pose then refined by
// RefineLoopPoseWithDepth. The odometry's keyframe fallback uses it too (odometry.h).
struct FeaturePoseMatch {
  Rigid3d query_from_match;
  int inliers = 0;  // PnP inliers
  int matches = 0;  // descriptor matches to a 3D point
};
std::optional<FeaturePoseMatch> MatchLoopFeatures(const LoopFeatures& query, const LoopFeatures& match,
                                                  const Camera& camera, const LoopDetectorOptions& options);

// An accepted loop: the query keyframe's camera in the match keyframe's camera frame.
struct LoopConstraint {
  size_t query = 0, match = 0;  // keyframe ids (order of AddKeyframe)
  Rigid3d match_from_query;
  int inliers = 0;
  double score = 0;  // normalized BoW score
};

struct LoopQueryStats {
  size_t queries = 0, candidates = 0, verified = 0, accepted = 0, rejected = 0;
  double query_ms_total = 0, verify_ms_total = 0;
};

// Causal detector: AddKeyframe(features) queries the database with the new keyframe, then adds it.
class LoopDetector {
 public:
  LoopDetector(const Vocabulary* vocabulary, const LoopDetectorOptions& options, const Camera& camera);
  // Returns the accepted loop of this keyframe, if any. t_ns: the keyframe's stamp.
  std::optional<LoopConstraint> AddKeyframe(int64_t t_ns, LoopFeatures features);
  // Relocalization (ORB-SLAM's, through the same database): a keyframe of a tracking segment that
  // began after a loss, at keyframe id segment_begin. Candidates are the keyframes before the
  // segment by BoW score, with no time gap, score normalization or temporal consistency (the lost
  // frames break all three); each is verified as a loop is (PnP, inliers, depth agreement). Adds
  // the keyframe like AddKeyframe; the constraint ties the segment to the map before it.
  std::optional<LoopConstraint> AddRelocalizationKeyframe(int64_t t_ns, LoopFeatures features, size_t segment_begin);
  const LoopQueryStats& stats() const { return stats_; }
  size_t size() const { return keyframes_.size(); }

 private:
  struct Entry {
    int64_t t_ns;
    LoopFeatures features;
    BowVector bow;
  };
  std::optional<LoopConstraint> Verify(size_t query, size_t match) const;
  // The first candidate (in order) that verifies, counted in stats_.
  std::optional<LoopConstraint> VerifyCandidates(size_t query, const std::vector<KeyframeDatabase::Result>& candidates);
  const Vocabulary* vocabulary_;
  LoopDetectorOptions options_;
  Camera camera_;
  KeyframeDatabase database_;
  std::vector<Entry> keyframes_;
  std::vector<std::optional<size_t>> consistent_;  // per past query: its best candidate (if any)
  LoopQueryStats stats_;
};

struct PoseGraphOptions {
  // The edge into a keyframe that began a tracking segment after a loss (a relocalization's
  // segment_starts): the odometry across the gap is only the last pose carried over, so the
  // relocalization loop, not this edge, places the segment.
  double segment_sigma_m = 1.0, segment_sigma_rad = 1.0;
  // Per edge. Odometry between consecutive keyframes is locally much better than a loop's PnP pose;
  // picked on a synthetic two-lap sequence (docs/tools/vio_run.md): equal sigmas (1 cm / 0.005 rad
  // both) gave 1.36 cm ATE and twice the frame-to-frame error, these 0.50 cm and none added.
  double odometry_sigma_m = 0.002, odometry_sigma_rad = 0.001;
  double loop_sigma_m = 0.02, loop_sigma_rad = 0.01;
  double loop_huber = 1.0;  // robust loss on loop edges (in sigmas)
  int max_iterations = 50;
  Status Check() const;
};

struct PoseGraphResult {
  std::vector<Rigid3d> world_from_keyframe;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
};

// Keyframe poses from odometry (consecutive edges: their relative poses) + loop edges; the first
// keyframe is fixed. gravity_world non-empty: 4-DoF (each keyframe's rotation changes by a yaw
// about gravity only), else 6-DoF. segment_starts: keyframes that began a tracking segment after
// a loss (their incoming odometry edge gets the segment sigmas).
Expected<PoseGraphResult> OptimizePoseGraph(const std::vector<Rigid3d>& world_from_keyframe,
                                            const std::vector<LoopConstraint>& loops,
                                            const std::optional<Eigen::Vector3d>& gravity_world,
                                            const PoseGraphOptions& options,
                                            const std::vector<size_t>& segment_starts = {});

}  // namespace semslam::vio
