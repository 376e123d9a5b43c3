#include "semslam/objects/object_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace semslam::objects {
namespace {

constexpr double kObjectMapForbidden = 1e9;

double ObjectMapLogit(double p) { return std::log(p / (1 - p)); }

// `box` grown by `margin` on every side.
OrientedBox3 ObjectMapInflated(const OrientedBox3& box, double margin) {
  OrientedBox3 b = box;
  b.size += Eigen::Vector3d::Constant(2 * margin);
  return b;
}

}  // namespace

Status ObjectMapOptions::Check() const {
  if (!(match_radius_m > 0)) return InvalidArgument(fmt::format("map match_radius_m must be > 0, got {}", match_radius_m));
  if (!(min_overlap_score > 0 && min_overlap_score <= 1))
    return InvalidArgument(fmt::format("map min_overlap_score must be in (0, 1], got {}", min_overlap_score));
  if (!(box_inflation_m >= 0)) return InvalidArgument("map box_inflation_m must be >= 0");
  if (!(duplicate_overlap >= 0 && duplicate_overlap <= 1))
    return InvalidArgument(fmt::format("map duplicate_overlap must be in [0, 1], got {}", duplicate_overlap));
  if (covisibility_frames < 1) return InvalidArgument("map covisibility_frames must be >= 1");
  if (!(voxel_size_m >= 0)) return InvalidArgument("map voxel_size_m must be >= 0");
  if (!(max_measurement_probability > 0 && max_measurement_probability < 1))
    return InvalidArgument("map max_measurement_probability must be in (0, 1)");
  if (!(existence_hit > 0.5 && existence_hit < 1)) return InvalidArgument("map existence_hit must be in (0.5, 1)");
  if (!(existence_miss > 0 && existence_miss < 0.5)) return InvalidArgument("map existence_miss must be in (0, 0.5)");
  if (!(existence_clamp > 0)) return InvalidArgument("map existence_clamp must be > 0");
  if (!(removal_probability >= 0 && removal_probability < 1))
    return InvalidArgument("map removal_probability must be in [0, 1)");
  if (!box.IsValid()) return InvalidArgument("map box quantiles must satisfy 0 <= z_low_quantile < z_high_quantile <= 1");
  return Status::Ok();
}

int MapObject::MostProbableClass() const {
  if (log_probs.empty()) return -1;
  return static_cast<int>(std::max_element(log_probs.begin(), log_probs.end()) - log_probs.begin());
}

double MapObject::Probability(int c) const {
  if (c < 0 || c >= static_cast<int>(log_probs.size())) return 0;
  return std::exp(log_probs[c]);
}

namespace {

// Key of the block of 4 x 4 x 4 voxels holding (x, y, z) (coordinates offset by 2^20 >= 0, 19
// bits per block coordinate), and the voxel's bit in the block's mask.
int64_t ObjectMapBlockKey(int64_t x, int64_t y, int64_t z) {
  constexpr int64_t kOffset = int64_t{1} << 20;
  return (((x + kOffset) >> 2) << 38) | (((y + kOffset) >> 2) << 19) | ((z + kOffset) >> 2);
}
uint64_t ObjectMapBlockBit(int64_t x, int64_t y, int64_t z) {
  return uint64_t{1} << (((x & 3) << 4) | ((y & 3) << 2) | (z & 3));
}

}  // namespace

bool VoxelBlockSet::Insert(int64_t x, int64_t y, int64_t z) {
  const int64_t key = ObjectMapBlockKey(x, y, z);
  if (key != last_key_ || last_mask_ == nullptr) {
    last_mask_ = &blocks_[key];
    last_key_ = key;
  }
  const uint64_t bit = ObjectMapBlockBit(x, y, z);
  if (*last_mask_ & bit) return false;
  *last_mask_ |= bit;
  ++size_;
  return true;
}

bool VoxelBlockSet::Contains(int64_t x, int64_t y, int64_t z) const {
  const auto it = blocks_.find(ObjectMapBlockKey(x, y, z));
  return it != blocks_.end() && (it->second & ObjectMapBlockBit(x, y, z));
}

double MapObject::Existence() const { return 1 / (1 + std::exp(-existence_log_odds)); }

ObjectMap::ObjectMap(ObjectMapOptions options, int num_classes)
    : options_(std::move(options)), num_classes_(std::max(num_classes, 1)) {}

void ObjectMap::BayesUpdate(std::vector<double>* log_probs, int label, double score, double max_probability) {
  const int c = static_cast<int>(log_probs->size());
  if (c <= 1 || label >= c) return;
  const double s = std::clamp(score, 1e-6, max_probability);
  const double other = std::log((1 - s) / (c - 1)), own = std::log(s);
  double mx = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < c; ++k) {
    if (label >= 0) (*log_probs)[k] += k == label ? own : other;  // label < 0: normalize only
    mx = std::max(mx, (*log_probs)[k]);
  }
  double sum = 0;
  for (double v : *log_probs) sum += std::exp(v - mx);
  const double norm = mx + std::log(sum);
  for (double& v : *log_probs) v -= norm;
}

Eigen::MatrixXd ObjectMap::ScoreCandidates(int frame, const std::vector<ObjectObservation>& observations,
                                           size_t* candidates) {
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(observations.size()),
                                                   static_cast<Eigen::Index>(objects_.size()), kObjectMapForbidden);
  for (size_t j = 0; j < objects_.size(); ++j) {
    const MapObject& obj = objects_[j];
    if (frame - obj.last_frame > options_.covisibility_frames) continue;
    const OrientedBox3 grown = ObjectMapInflated(obj.box, options_.box_inflation_m);
    for (size_t i = 0; i < observations.size(); ++i) {
      const ObjectObservation& o = observations[i];
      if (options_.require_same_class && o.label != obj.MostProbableClass()) continue;
      if (IntersectionVolume(grown, ObjectMapInflated(o.box, options_.box_inflation_m)) <= 0) continue;
      ++*candidates;
      // Stops early once S cannot reach min_overlap_score (the same decision, fewer queries).
      const double s = OverlapScore(indices_[j], o.points, options_.match_radius_m, options_.max_score_points,
                                    options_.min_overlap_score);
      if (s >= options_.min_overlap_score) cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = 1 - s;
    }
  }
  return cost;
}

void ObjectMap::AddPoints(size_t j, const std::vector<Eigen::Vector3f>& points) {
  MapObject& obj = objects_[j];
  const bool first = obj.points.empty();
  std::vector<Eigen::Vector3f>& fresh = fresh_scratch_;  // kept between calls: no page faults
  fresh.clear();
  const double leaf = options_.voxel_size_m;
  for (const auto& p : points) {
    if (leaf > 0) {
      // Within +-2^20 voxels: +-5 km at 5 mm.
      const int64_t kx = static_cast<int64_t>(std::floor(p.x() / leaf));
      const int64_t ky = static_cast<int64_t>(std::floor(p.y() / leaf));
      const int64_t kz = static_cast<int64_t>(std::floor(p.z() / leaf));
      if (!obj.voxels.Insert(kx, ky, kz)) continue;
    }
    fresh.push_back(p);
  }
  if (fresh.empty()) return;
  obj.points.insert(obj.points.end(), fresh.begin(), fresh.end());
  indices_[j].Add(fresh);
  std::vector<Eigen::Vector2d>& xy = hull_scratch_;
  xy.assign(obj.hull.begin(), obj.hull.end());
  if (first) obj.z_min = obj.z_max = fresh.front().z();
  for (const auto& p : fresh) {
    xy.emplace_back(p.x(), p.y());
    obj.z_min = std::min<double>(obj.z_min, p.z());
    obj.z_max = std::max<double>(obj.z_max, p.z());
  }
  obj.hull = ConvexHull2dInPlace(&xy, &chain_scratch_);
  if (options_.box.z_low_quantile == 0 && options_.box.z_high_quantile == 1)
    obj.box = BoxFromFootprintHull(obj.hull, obj.z_min, obj.z_max, &obj.yaw_votes);
  else
    obj.box = FitGravityAlignedBox(obj.points, options_.box, &obj.yaw_votes);
}

void ObjectMap::Merge(size_t j, const ObjectObservation& o, int frame) {
  objects_[j].yaw_votes.Merge(o.yaw_votes);
  AddPoints(j, o.points);
  MapObject& object = objects_[j];
  BayesUpdate(&object.log_probs, o.label, o.score, options_.max_measurement_probability);
  ++object.observations;
  object.last_frame = frame;
  object.existence_log_odds =
      std::min(options_.existence_clamp, object.existence_log_odds + ObjectMapLogit(options_.existence_hit));
}

MapObject ObjectMap::Create(const ObjectObservation& o, int frame) {
  MapObject obj;
  obj.id = next_id_++;
  obj.log_probs.assign(num_classes_, -std::log(static_cast<double>(num_classes_)));
  BayesUpdate(&obj.log_probs, o.label, o.score, options_.max_measurement_probability);
  obj.observations = 1;
  obj.yaw_votes = o.yaw_votes;
  obj.first_frame = obj.last_frame = frame;
  obj.existence_log_odds = ObjectMapLogit(options_.existence_hit);
  return obj;
}

void ObjectMap::FuseDuplicates(const std::vector<char>& touched, std::vector<char>* absorbed,
                               FrameAssociation* result) {
  if (options_.duplicate_overlap <= 0) return;
  for (size_t j = 0; j < objects_.size(); ++j) {
    if (!touched[j] || (*absorbed)[j]) continue;
    for (size_t k = 0; k < objects_.size(); ++k) {
      if (k == j || (*absorbed)[k] || (*absorbed)[j]) continue;
      if (objects_[k].MostProbableClass() != objects_[j].MostProbableClass()) continue;
      const double smaller = std::min(objects_[j].box.Volume(), objects_[k].box.Volume());
      if (!(smaller > 0) ||
          IntersectionVolume(objects_[j].box, objects_[k].box) < options_.duplicate_overlap * smaller)
        continue;
      // The object with more points absorbs the other: points, evidence (the product of the two
      // posteriors under the uniform prior), counts and frames.
      const size_t dst = objects_[j].points.size() >= objects_[k].points.size() ? j : k, src = dst == j ? k : j;
      MapObject& d = objects_[dst];
      const MapObject& o = objects_[src];
      d.yaw_votes.Merge(o.yaw_votes);
      AddPoints(dst, o.points);
      for (size_t c = 0; c < d.log_probs.size(); ++c) d.log_probs[c] += o.log_probs[c];
      BayesUpdate(&d.log_probs, -1, 1, options_.max_measurement_probability);  // normalizes only
      d.observations += o.observations;
      d.first_frame = std::min(d.first_frame, o.first_frame);
      d.last_frame = std::max(d.last_frame, o.last_frame);
      d.existence_log_odds = std::max(d.existence_log_odds, o.existence_log_odds);
      for (int64_t& id : result->object_ids)
        if (id == o.id) id = d.id;
      (*absorbed)[src] = 1;
      ++result->duplicates;
    }
  }
}

FrameAssociation ObjectMap::Update(int frame, const std::vector<ObjectObservation>& observations,
                                   const InViewTest& in_view) {
  FrameAssociation result;
  result.object_ids.assign(observations.size(), 0);
  const Eigen::MatrixXd cost = ScoreCandidates(frame, observations, &result.candidates);
  const std::vector<int> match = SolveAssignment(cost, kObjectMapForbidden);
  std::vector<char> updated(objects_.size(), 0);
  const size_t existing = objects_.size();
  for (size_t i = 0; i < observations.size(); ++i) {
    if (match[i] >= 0) {
      Merge(match[i], observations[i], frame);
      updated[match[i]] = 1;
      result.object_ids[i] = objects_[match[i]].id;
      ++result.merged;
    } else {
      objects_.push_back(Create(observations[i], frame));
      indices_.emplace_back(std::vector<Eigen::Vector3f>{}, options_.match_radius_m);
      AddPoints(objects_.size() - 1, observations[i].points);
      result.object_ids[i] = objects_.back().id;
      ++result.created;
    }
  }
  std::vector<char> touched(objects_.size(), 0), absorbed(objects_.size(), 0);
  for (size_t j = 0; j < objects_.size(); ++j) touched[j] = j >= existing || updated[j];
  FuseDuplicates(touched, &absorbed, &result);
  // Existence decay of the objects in view that no observation updated; removal.
  std::vector<MapObject> kept;
  std::vector<PointIndex> kept_indices;
  for (size_t j = 0; j < objects_.size(); ++j) {
    MapObject& obj = objects_[j];
    if (absorbed[j]) continue;
    if (j < existing && !updated[j] && in_view && in_view(obj))
      obj.existence_log_odds =
          std::max(-options_.existence_clamp, obj.existence_log_odds + ObjectMapLogit(options_.existence_miss));
    if (obj.Existence() < options_.removal_probability) {
      ++result.removed;
      continue;
    }
    kept.push_back(std::move(obj));
    kept_indices.push_back(std::move(indices_[j]));
  }
  objects_ = std::move(kept);
  indices_ = std::move(kept_indices);
  return result;
}

DepthVerdict CheckPointAgainstDepth(const Eigen::Vector3d& p_cam, const Camera& camera, const float* depth, int width,
                                    int height, int* x, int* y) {
  if (!(p_cam.z() > 0)) return DepthVerdict::kUnknown;
  const auto uv = camera.Project(p_cam);
  if (!uv) return DepthVerdict::kUnknown;
  *x = static_cast<int>(std::lround(uv->x()));
  *y = static_cast<int>(std::lround(uv->y()));
  if (*x < 0 || *y < 0 || *x >= width || *y >= height) return DepthVerdict::kUnknown;
  const float d = depth[static_cast<size_t>(*y) * static_cast<size_t>(width) + static_cast<size_t>(*x)];
  if (!(d > 0)) return DepthVerdict::kUnknown;
  const double margin = 0.05 + 0.02 * p_cam.z();
  if (d > p_cam.z() + margin) return DepthVerdict::kThrough;
  return d >= p_cam.z() - margin ? DepthVerdict::kOnSurface : DepthVerdict::kHidden;
}

SeenThroughCount CountSeenThrough(const std::vector<Eigen::Vector3f>& points_world, const Camera& camera,
                                  const Rigid3d& world_from_cam, const float* depth, int width, int height) {
  const Rigid3d cam_from_world = world_from_cam.Inverse();
  const size_t step = std::max<size_t>(1, points_world.size() / 200);
  SeenThroughCount c;
  for (size_t i = 0; i < points_world.size(); i += step) {
    int x = 0, y = 0;
    const DepthVerdict v =
        CheckPointAgainstDepth(cam_from_world * points_world[i].cast<double>(), camera, depth, width, height, &x, &y);
    c.tested += v == DepthVerdict::kThrough || v == DepthVerdict::kOnSurface;
    c.through += v == DepthVerdict::kThrough;
  }
  return c;
}

}  // namespace semslam::objects
