// The object map (issue 19 items 2 and 3): map objects with accumulated world-frame clouds, a class
// distribution updated by recursive Bayes and an existence probability. Each frame's observations
// are associated with the objects seen in the last covisibility_frames frames whose inflated box
// overlaps the observation's box, scored by S = M / N (association.h), assigned by the Hungarian
// method; matched observations merge (points appended, re-voxelized), unmatched ones create
// objects, and objects in view but not re-observed lose existence and are removed below a threshold.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "semslam/core/box3.h"
#include "semslam/core/camera.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"
#include "semslam/objects/association.h"
#include "semslam/objects/box_fit.h"
#include "semslam/objects/observation.h"

namespace semslam::objects {

struct ObjectMapOptions {
  double match_radius_m = 0.02;      // radius of S = M / N
  // S is estimated on at most this many of the observation's points (every k-th; 0: all): with
  // 1000 points its standard error is below 1.6 %.
  size_t max_score_points = 1000;
  double min_overlap_score = 0.2;    // S below this is no match
  double box_inflation_m = 0.10;     // candidates: boxes overlapping after growing each side by this
  int covisibility_frames = 30;      // candidates: objects observed in the last this many frames
  bool require_same_class = false;   // candidates must share the observation's most probable class
  // Duplicates: after a frame's merges, an object it updated or created absorbs every object of
  // the same most probable class whose box intersects its box by at least this share of the
  // smaller box's volume (partial views of one object whose clouds do not overlap; 0: off).
  double duplicate_overlap = 0.5;
  // Re-voxelization of a merged cloud: a merged point is kept when its voxel holds no point yet
  // (0: every point is kept).
  double voxel_size_m = 0.005;
  // Class likelihood of an observation of class c with score s: min(s, max_measurement_probability)
  // for c, the rest spread evenly over the other classes.
  double max_measurement_probability = 0.95;
  // Existence, in log-odds: an object starts at logit(existence_hit); each observation adds
  // logit(existence_hit), each frame in view without observation adds logit(existence_miss);
  // clamped to +-existence_clamp; removed when the probability falls below removal_probability.
  double existence_hit = 0.7;
  double existence_miss = 0.4;
  double existence_clamp = 4.0;
  double removal_probability = 0.1;
  BoxFitOptions box;
  Status Check() const;
};

// The occupied voxels of a cloud (integer voxel coordinates within +-2^20), stored as one 64-bit
// mask per block of 4 x 4 x 4 voxels: a surface's voxels take ~1/16 of the hash entries of a set
// of voxel keys, and the last block is cached (clouds come in scan order).
class VoxelBlockSet {
 public:
  VoxelBlockSet() = default;
  VoxelBlockSet(const VoxelBlockSet& o) : blocks_(o.blocks_), size_(o.size_) {}  // the cache is not copied
  VoxelBlockSet& operator=(const VoxelBlockSet& o) {
    if (this != &o) *this = VoxelBlockSet(o);
    return *this;
  }
  // The nodes move with the map, so the cache stays valid; the moved-from set is left empty.
  VoxelBlockSet(VoxelBlockSet&& o) noexcept
      : blocks_(std::move(o.blocks_)), last_key_(o.last_key_), last_mask_(o.last_mask_), size_(o.size_) {
    o.Clear();
  }
  VoxelBlockSet& operator=(VoxelBlockSet&& o) noexcept {
    if (this != &o) {
      blocks_ = std::move(o.blocks_);
      last_key_ = o.last_key_;
      last_mask_ = o.last_mask_;
      size_ = o.size_;
      o.Clear();
    }
    return *this;
  }
  void Clear() {
    blocks_.clear();
    last_key_ = -1;
    last_mask_ = nullptr;
    size_ = 0;
  }

  // Marks voxel (x, y, z) occupied; false when it was already.
  bool Insert(int64_t x, int64_t y, int64_t z);
  bool Contains(int64_t x, int64_t y, int64_t z) const;
  size_t size() const { return size_; }

 private:
  std::unordered_map<int64_t, uint64_t> blocks_;
  int64_t last_key_ = -1;
  uint64_t* last_mask_ = nullptr;  // blocks_[last_key_] (references survive rehashing)
  size_t size_ = 0;
};

struct MapObject {
  int64_t id = 0;
  std::vector<Eigen::Vector3f> points;  // world frame, at most one per voxel of voxel_size_m
  VoxelBlockSet voxels;                 // the occupied voxels
  std::vector<Eigen::Vector2d> hull;    // xy convex hull of the points
  YawVotes yaw_votes;                   // its observations' (the box's direction, box_fit.h)
  double z_min = 0, z_max = 0;
  std::vector<double> log_probs;        // per class id, normalized (log-sum-exp 0)
  OrientedBox3 box;
  int observations = 0;
  int first_frame = 0, last_frame = 0;  // frame indices (in the order fed)
  double existence_log_odds = 0;
  int64_t track_id = 0;  // the tracker's track that followed it last (0: none)

  int MostProbableClass() const;
  double Probability(int c) const;
  double Existence() const;
};

// Free-space evidence of a moving object (map_objects' dynamic test): of up to 200 of the points
// (every k-th) in front of the camera and inside the image where `depth` (metres, 0 = none,
// width x height) has a value, how many the depth confirms (within 5 cm + 2 % of the point's
// depth) and how many it sees through (the measured surface farther than that); points hidden
// behind nearer surfaces count as neither. A static surface is seen or hidden, never seen through.
struct SeenThroughCount {
  size_t tested = 0, through = 0;
};
// One camera-frame point against `depth` at its pixel, the test of the free-space evidence above
// and of the support completion (support.h): kThrough when the measured surface is farther than
// the point by more than 5 cm + 2 % of its depth, kOnSurface within that margin, kHidden nearer;
// kUnknown behind the camera, outside the image or without depth. *x, *y: its pixel.
enum class DepthVerdict { kUnknown, kThrough, kOnSurface, kHidden };
DepthVerdict CheckPointAgainstDepth(const Eigen::Vector3d& p_cam, const Camera& camera, const float* depth, int width,
                                    int height, int* x, int* y);
SeenThroughCount CountSeenThrough(const std::vector<Eigen::Vector3f>& points_world, const Camera& camera,
                                  const Rigid3d& world_from_cam, const float* depth, int width, int height);

// Which map objects are in view of the current frame (visible and not occluded): the caller's
// test (map_objects projects the box centre into the depth image).
using InViewTest = std::function<bool(const MapObject&)>;

struct FrameAssociation {
  // Per observation of the frame: the map object id it updated or created.
  std::vector<int64_t> object_ids;
  size_t merged = 0, created = 0, removed = 0, candidates = 0;
  size_t duplicates = 0;  // objects absorbed by another (FuseDuplicates)
};

class ObjectMap {
 public:
  ObjectMap(ObjectMapOptions options, int num_classes);

  // Associates and integrates one frame's observations (frame = increasing frame index).
  FrameAssociation Update(int frame, const std::vector<ObjectObservation>& observations, const InViewTest& in_view);

  const std::vector<MapObject>& objects() const { return objects_; }
  std::vector<MapObject>& mutable_objects() { return objects_; }
  int num_classes() const { return num_classes_; }

  // The Bayes update of a distribution (log domain, normalized) by one observation; label < 0
  // only normalizes.
  static void BayesUpdate(std::vector<double>* log_probs, int label, double score, double max_probability);

 private:
  Eigen::MatrixXd ScoreCandidates(int frame, const std::vector<ObjectObservation>& observations, size_t* candidates);
  void Merge(size_t j, const ObjectObservation& observation, int frame);
  // Adds the points of new voxels to object j's cloud, index, hull and box.
  void AddPoints(size_t j, const std::vector<Eigen::Vector3f>& points);
  MapObject Create(const ObjectObservation& observation, int frame);
  // Absorbs duplicates of the objects flagged in `touched` (FrameAssociation::duplicates);
  // absorbed objects are flagged in `absorbed` and their ids remapped in result->object_ids.
  void FuseDuplicates(const std::vector<char>& touched, std::vector<char>* absorbed, FrameAssociation* result);

  ObjectMapOptions options_;
  int num_classes_;
  int64_t next_id_ = 1;
  std::vector<MapObject> objects_;
  std::vector<PointIndex> indices_;  // neighbour grid per object (cells of match_radius_m), grown by merges
  // AddPoints' buffers, kept between calls (their memory stays mapped: no page faults per merge).
  std::vector<Eigen::Vector3f> fresh_scratch_;
  std::vector<Eigen::Vector2d> hull_scratch_, chain_scratch_;
};

}  // namespace semslam::objects
