#include "semslam/objects/observation.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "semslam/objects/box_fit.h"

namespace semslam::objects {
namespace {

using ObservationCloud = pcl::PointCloud<pcl::PointXYZ>;

ObservationCloud::Ptr ObservationToPcl(const std::vector<Eigen::Vector3f>& points) {
  ObservationCloud::Ptr cloud(new ObservationCloud);
  cloud->reserve(points.size());
  for (const auto& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return cloud;
}

std::vector<Eigen::Vector3f> ObservationFromPcl(const ObservationCloud& cloud) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(cloud.size());
  for (const auto& p : cloud) out.emplace_back(p.x, p.y, p.z);
  return out;
}

// Pixels, label votes and confidence sum of one instance.
struct ObservationMask {
  std::vector<int> pixels;
  std::map<uint16_t, size_t> votes;
  double confidence_sum = 0;
};

// The yaw votes of one instance's pixels (ObjectObservation::yaw_votes).
YawVotes ObservationYawVotes(const std::vector<int>& pixels, const float* depth, const LabelImage& instances,
                             const Camera& camera, const Rigid3d& world_from_cam) {
  YawVotes votes;
  const int w = instances.width(), h = instances.height();
  const Eigen::Matrix3d r = world_from_cam.rotation.toRotationMatrix();
  for (int i : pixels) {
    const int x = i % w, y = i / w;
    if (x + 1 >= w || y + 1 >= h) continue;
    const uint16_t id = instances.at(x, y);
    const float d0 = depth[i], dx = depth[i + 1], dy = depth[i + w];
    if (instances.at(x + 1, y) != id || instances.at(x, y + 1) != id || !(dx > 0) || !(dy > 0)) continue;
    const double jump = 0.05 + 0.02 * d0;
    if (std::abs(dx - d0) > jump || std::abs(dy - d0) > jump) continue;
    const auto p0 = camera.Backproject(Eigen::Vector2d(x, y), d0);
    const auto px = camera.Backproject(Eigen::Vector2d(x + 1, y), dx);
    const auto py = camera.Backproject(Eigen::Vector2d(x, y + 1), dy);
    if (!p0 || !px || !py) continue;
    const Eigen::Vector3d n = r * (*px - *p0).cross(*py - *p0);
    const double norm = n.norm();
    if (!(norm > 0) || std::abs(n.z()) > 0.2 * norm) continue;
    votes.Add(std::atan2(n.y(), n.x()));
  }
  return votes;
}

}  // namespace

Status ObservationOptions::Check() const {
  if (!(voxel_size_m >= 0)) return InvalidArgument(fmt::format("observation voxel_size_m {} < 0", voxel_size_m));
  if (outlier_neighbors < 0) return InvalidArgument("observation outlier_neighbors < 0");
  if (!(outlier_stddev > 0)) return InvalidArgument("observation outlier_stddev must be > 0");
  if (min_points < 1) return InvalidArgument("observation min_points must be >= 1");
  return Status::Ok();
}

std::vector<Eigen::Vector3f> VoxelDownsample(const std::vector<Eigen::Vector3f>& points, double leaf_m) {
  if (leaf_m <= 0 || points.empty()) return points;
  ObservationCloud::Ptr cloud = ObservationToPcl(points);
  ObservationCloud out;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  const float leaf = static_cast<float>(leaf_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(out);
  return ObservationFromPcl(out);
}

Expected<std::vector<ObjectObservation>> ExtractObservations(
    const float* depth, const LabelImage& instances, const LabelImage& labels, const ConfidenceImage* confidence,
    const std::vector<double>& scores, const Camera& camera, const Rigid3d& world_from_cam,
    const std::vector<bool>& is_object, const ObservationOptions& options) {
  const int w = instances.width(), h = instances.height();
  if (labels.width() != w || labels.height() != h)
    return InvalidArgument(fmt::format("instance image {}x{} and label image {}x{} differ", w, h, labels.width(),
                                       labels.height()));
  std::map<uint16_t, ObservationMask> masks;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint16_t id = instances.at(x, y);
      const int i = y * w + x;
      if (id == 0 || !(depth[i] > 0)) continue;
      ObservationMask& m = masks[id];
      m.pixels.push_back(i);
      ++m.votes[labels.at(x, y)];
      if (confidence != nullptr) m.confidence_sum += confidence->at(x, y);
    }
  std::vector<ObjectObservation> out;
  for (auto& [id, m] : masks) {
    if (m.pixels.size() < options.min_pixels) continue;
    const auto best = std::max_element(m.votes.begin(), m.votes.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    const uint16_t label = best->first;
    if (label >= is_object.size() || !is_object[label]) continue;
    ObjectObservation o;
    o.instance = id;
    o.label = label;
    o.pixels = m.pixels.size();
    o.score = 1.0;
    if (id < scores.size() && scores[id] >= 0) o.score = scores[id];
    else if (confidence != nullptr) o.score = m.confidence_sum / static_cast<double>(m.pixels.size());
    std::vector<Eigen::Vector3f> pts;
    pts.reserve(m.pixels.size());
    for (int i : m.pixels) {
      auto p = camera.Backproject(Eigen::Vector2d(i % w, i / w), depth[i]);
      if (p) pts.push_back((world_from_cam * *p).cast<float>());
    }
    ObservationCloud::Ptr cloud = ObservationToPcl(pts);
    if (options.outlier_neighbors > 0 && cloud->size() > static_cast<size_t>(options.outlier_neighbors)) {
      ObservationCloud::Ptr kept(new ObservationCloud);
      pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
      sor.setInputCloud(cloud);
      sor.setMeanK(options.outlier_neighbors);
      sor.setStddevMulThresh(options.outlier_stddev);
      sor.filter(*kept);
      cloud = kept;
    }
    o.points = VoxelDownsample(ObservationFromPcl(*cloud), options.voxel_size_m);
    if (o.points.size() < options.min_points) continue;
    o.yaw_votes = ObservationYawVotes(m.pixels, depth, instances, camera, world_from_cam);
    o.box = FitGravityAlignedBox(o.points, {}, &o.yaw_votes);
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace semslam::objects
