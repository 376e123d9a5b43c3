#include "semslam/eval/reconstruction_sampling.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <unordered_map>

#include <Eigen/Geometry>

#include "number_text.h"

namespace semslam::eval {

Status SurfaceSamplingOptions::Check() const {
  if (!(density_per_m2 > 0) || !std::isfinite(density_per_m2))
    return InvalidArgument("sampling density must be a positive number of points per m^2, got " +
                           std::to_string(density_per_m2));
  if (max_samples == 0) return InvalidArgument("max_samples must be positive");
  if (max_samples > kMaxSurfaceSamples)
    return InvalidArgument("max_samples must be at most " + std::to_string(kMaxSurfaceSamples) + " (sample indices are 32-bit), got " +
                           std::to_string(max_samples));
  return Status::Ok();
}

namespace {

std::string Point(const Eigen::Vector3f& p) { return "(" + internal::ShortText(p.x()) + ", " + internal::ShortText(p.y()) + ", " + internal::ShortText(p.z()) + ")"; }

// Areas of every face (double; finite for any finite float vertices). Fails on a face with a
// non-finite vertex: its area, normal and samples would be undefined.
Status FaceAreas(const Mesh& mesh, std::vector<double>* areas, double* total_area) {
  const size_t nf = mesh.faces.size();
  areas->assign(nf, 0.0);
  *total_area = 0;
  for (size_t f = 0; f < nf; ++f) {
    const auto& t = mesh.faces[f];
    for (uint32_t v : t)
      if (!mesh.vertices[v].allFinite())
        return InvalidArgument("face " + std::to_string(f) + " uses vertex " + std::to_string(v) + " at " +
                               Point(mesh.vertices[v]) + ", which is not finite");
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    (*areas)[f] = 0.5 * (b - a).cross(c - a).norm();
    *total_area += (*areas)[f];
  }
  return Status::Ok();
}

}  // namespace

namespace {
// Roberts' R2 sequence: 1/phi2 and 1/phi2^2 with phi2 the plastic number.
constexpr double kPlastic = 1.32471795724474602596;
constexpr double kR2Alpha1 = 1.0 / kPlastic;
constexpr double kR2Alpha2 = 1.0 / (kPlastic * kPlastic);
}  // namespace

Expected<PointCloud> SampleMeshSurface(const Mesh& mesh, const SurfaceSamplingOptions& options,
                                       std::vector<uint32_t>* face_of_sample) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  SEMSLAM_RETURN_IF_ERROR(mesh.Validate());
  if (mesh.faces.empty()) return FailedPrecondition("cannot sample a surface: the mesh has no faces");

  const size_t nf = mesh.faces.size();
  std::vector<double> areas;
  double total_area = 0;
  SEMSLAM_RETURN_IF_ERROR(FaceAreas(mesh, &areas, &total_area));
  // Bounded before anything is allocated; compared in double (the count may be far beyond size_t).
  const double expected = total_area * options.density_per_m2;
  if (!(expected <= static_cast<double>(options.max_samples)))
    return InvalidArgument("sampling " + internal::ShortText(total_area) + " m^2 of surface at " + internal::ShortText(options.density_per_m2) +
                           " points/m^2 (--density_per_m2) would give " + internal::ShortText(expected) +
                           " samples, more than the limit of " + std::to_string(options.max_samples) +
                           " (max_samples); lower the density or check the mesh's units");

  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<uint32_t> counts(nf);
  size_t total = 0;
  for (size_t f = 0; f < nf; ++f) {
    const double e = areas[f] * options.density_per_m2;
    counts[f] = static_cast<uint32_t>(std::floor(e + uni(rng)));
    total += counts[f];
  }
  // Rounding adds at most one sample per face: only a mesh of billions of faces gets here.
  if (total > kMaxSurfaceSamples)
    return InvalidArgument("sampling " + std::to_string(nf) + " faces gives " + std::to_string(total) +
                           " samples, more than the hard limit of " + std::to_string(kMaxSurfaceSamples) +
                           "; lower the density (--density_per_m2)");

  PointCloud out;
  out.vertices.reserve(total);
  out.normals.reserve(total);
  const bool labels = mesh.has_face_labels() || mesh.has_labels();
  const bool colors = mesh.has_colors();
  if (labels) out.labels.reserve(total);
  if (colors) out.colors.reserve(total);
  if (face_of_sample != nullptr) {
    face_of_sample->clear();
    face_of_sample->reserve(total);
  }
  for (size_t f = 0; f < nf; ++f) {
    if (counts[f] == 0) continue;
    const auto& t = mesh.faces[f];
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double nn = n.norm();
    n = nn > 0 ? Eigen::Vector3d(n / nn) : Eigen::Vector3d::Zero();
    // Low-discrepancy points in the unit square (R2 sequence with a random offset per triangle),
    // folded into the triangle: uniform by area, with much less sampling noise than i.i.d. points.
    const double ou = uni(rng), ov = uni(rng);
    for (uint32_t k = 0; k < counts[f]; ++k) {
      double u = ou + kR2Alpha1 * (k + 1), v = ov + kR2Alpha2 * (k + 1);
      u -= std::floor(u);
      v -= std::floor(v);
      if (u + v > 1.0) {
        u = 1.0 - u;
        v = 1.0 - v;
      }
      const double wa = 1.0 - u - v, wb = u, wc = v;
      const Eigen::Vector3f p = (wa * a + wb * b + wc * c).cast<float>();
      out.vertices.push_back(p);
      out.normals.push_back(n.cast<float>());
      // The Euclidean-nearest vertex (as label transfer does it; not the largest barycentric weight).
      int nearest = 0;
      float best = (mesh.vertices[t[0]] - p).squaredNorm();
      for (int v = 1; v < 3; ++v) {
        const float d = (mesh.vertices[t[v]] - p).squaredNorm();
        if (d < best) {
          best = d;
          nearest = v;
        }
      }
      if (labels) out.labels.push_back(mesh.has_face_labels() ? mesh.face_labels[f] : mesh.labels[t[nearest]]);
      if (colors) out.colors.push_back(mesh.colors[t[nearest]]);
      if (face_of_sample != nullptr) face_of_sample->push_back(static_cast<uint32_t>(f));
    }
  }
  return out;
}

namespace {

struct VoxelAccumulator {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  Eigen::Vector3d color = Eigen::Vector3d::Zero();
  double confidence = 0;
  uint32_t count = 0;
  uint32_t first = 0;  // index of the first point, for deterministic order
};

template <typename T>
T Majority(std::vector<std::pair<T, uint32_t>>& votes) {
  std::sort(votes.begin(), votes.end());
  T best = votes.front().first;
  size_t best_n = 0;
  for (size_t i = 0; i < votes.size();) {
    size_t j = i;
    while (j < votes.size() && votes[j].first == votes[i].first) ++j;
    if (j - i > best_n) {
      best_n = j - i;
      best = votes[i].first;
    }
    i = j;
  }
  return best;
}

}  // namespace

namespace {

// Point index -> 63-bit voxel key (21 bits per axis, offset by kVoxelKeyRange), sorted by key.
// Every grid index is range-checked in double before the integer conversion.
Expected<std::vector<std::pair<uint64_t, uint32_t>>> SortedVoxelKeys(const PointCloud& cloud, double voxel_size_m) {
  const size_t n = cloud.vertices.size();
  if (n > std::numeric_limits<uint32_t>::max())
    return InvalidArgument("voxel downsampling takes at most 2^32 - 1 points, got " + std::to_string(n));
  const double inv = 1.0 / voxel_size_m;
  const double lo = -static_cast<double>(kVoxelKeyRange), hi = static_cast<double>(kVoxelKeyRange);
  std::vector<std::pair<uint64_t, uint32_t>> keyed(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = cloud.vertices[i];
    uint64_t key = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const double g = std::floor(p[axis] * inv);
      if (!(g >= lo && g < hi))  // also NaN
        return InvalidArgument("voxel size " + internal::ShortText(voxel_size_m) + " m: the grid index of point " + std::to_string(i) +
                               " " + Point(p) + " is " + internal::ShortText(g) + " on " + "xyz"[axis] +
                               ", outside the 21-bit key range (+-" + std::to_string(kVoxelKeyRange) +
                               " voxels); use a larger voxel or crop the input");
      key = (key << 21) | static_cast<uint64_t>(static_cast<int64_t>(g) + kVoxelKeyRange);
    }
    keyed[i] = {key, static_cast<uint32_t>(i)};
  }
  // Sorted by voxel key: deterministic and cache friendly.
  std::sort(keyed.begin(), keyed.end());
  return keyed;
}

}  // namespace

Expected<PointCloud> VoxelDownsample(const PointCloud& cloud, double voxel_size_m) {
  PointCloud out = cloud;
  out.faces.clear();
  out.face_labels.clear();
  if (!(voxel_size_m > 0) || cloud.vertices.empty()) return out;

  const size_t n = cloud.vertices.size();
  SEMSLAM_ASSIGN_OR_RETURN(const auto keyed, SortedVoxelKeys(cloud, voxel_size_m));

  out = PointCloud();
  const bool normals = cloud.has_normals(), colors = cloud.has_colors(), labels = cloud.has_labels(),
             instances = cloud.has_instances(), confidences = cloud.has_confidences();
  std::vector<std::pair<uint16_t, uint32_t>> label_votes;
  std::vector<std::pair<uint32_t, uint32_t>> instance_votes;
  for (size_t i = 0; i < n;) {
    size_t j = i;
    while (j < n && keyed[j].first == keyed[i].first) ++j;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), nsum = Eigen::Vector3d::Zero(), csum = Eigen::Vector3d::Zero();
    double conf = 0;
    label_votes.clear();
    instance_votes.clear();
    for (size_t k = i; k < j; ++k) {
      const uint32_t idx = keyed[k].second;
      sum += cloud.vertices[idx].cast<double>();
      if (normals) nsum += cloud.normals[idx].cast<double>();
      if (colors) csum += Eigen::Vector3d(cloud.colors[idx][0], cloud.colors[idx][1], cloud.colors[idx][2]);
      if (labels) label_votes.push_back({cloud.labels[idx], 0});
      if (instances) instance_votes.push_back({cloud.instances[idx], 0});
      if (confidences) conf += cloud.confidences[idx];
    }
    const double m = static_cast<double>(j - i);
    out.vertices.push_back((sum / m).cast<float>());
    if (normals) {
      const double nn = nsum.norm();
      out.normals.push_back(nn > 0 ? Eigen::Vector3f((nsum / nn).cast<float>()) : Eigen::Vector3f::Zero());
    }
    if (colors) {
      const Eigen::Vector3d c = csum / m;
      out.colors.push_back({static_cast<uint8_t>(std::lround(c.x())), static_cast<uint8_t>(std::lround(c.y())),
                            static_cast<uint8_t>(std::lround(c.z()))});
    }
    if (labels) out.labels.push_back(Majority(label_votes));
    if (instances) out.instances.push_back(Majority(instance_votes));
    if (confidences) out.confidences.push_back(static_cast<float>(conf / m));
    i = j;
  }
  return out;
}

}  // namespace semslam::eval
