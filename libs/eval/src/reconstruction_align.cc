#include "semslam/eval/reconstruction_align.h"

#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Dense>

#include "semslam/core/file_util.h"
#include "semslam/eval/reconstruction_sampling.h"
#include "number_text.h"

namespace semslam::eval {

void TransformMesh(const Eigen::Matrix4d& m, Mesh* mesh) {
  const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = m.topRightCorner<3, 1>();
  for (auto& v : mesh->vertices) v = (a * v.cast<double>() + t).cast<float>();
  if (mesh->has_normals()) {
    const double s = std::cbrt(a.determinant());
    const Eigen::Matrix3d r = s > 0 ? Eigen::Matrix3d(a / s) : Eigen::Matrix3d::Identity();
    for (auto& n : mesh->normals) n = (r * n.cast<double>()).cast<float>();
  }
}

Status IcpOptions::Check() const {
  if (!(max_correspondence_distance_m > 0))
    return InvalidArgument("ICP max correspondence distance must be > 0 m, got " +
                           std::to_string(max_correspondence_distance_m));
  if (max_iterations < 1) return InvalidArgument("ICP needs at least one iteration");
  if (max_source_points < 6) return InvalidArgument("ICP needs at least 6 source points");
  return Status::Ok();
}

Expected<IcpResult> RefinePointToPlane(const std::vector<Eigen::Vector3f>& source, const SurfaceDistance& target,
                                       const IcpOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  std::vector<Eigen::Vector3f> used;
  const size_t stride =
      std::max<size_t>(1, (source.size() + options.max_source_points - 1) / options.max_source_points);
  for (size_t i = 0; i < source.size(); i += stride) used.push_back(source[i]);

  IcpResult result;
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  Eigen::Vector3d trans = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3f> moved(used.size());
  for (int it = 0; it < options.max_iterations; ++it) {
    for (size_t i = 0; i < used.size(); ++i) moved[i] = (rot * used[i].cast<double>() + trans).cast<float>();
    const DistanceQuery q = target.Query(moved, /*want_closest=*/true);
    Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    size_t inliers = 0;
    double sq = 0;
    for (size_t i = 0; i < moved.size(); ++i) {
      if (!(q.distances[i] <= options.max_correspondence_distance_m)) continue;
      const Eigen::Vector3d n = target.Normal(q.nearest[i]).cast<double>();
      if (n.squaredNorm() < 0.5) continue;
      const Eigen::Vector3d p = moved[i].cast<double>();
      const double r = n.dot(p - q.closest[i].cast<double>());
      Eigen::Matrix<double, 6, 1> j;
      j << p.cross(n), n;
      h.noalias() += j * j.transpose();
      g.noalias() += j * r;
      sq += r * r;
      ++inliers;
    }
    result.iterations = it + 1;
    result.inlier_fraction = used.empty() ? 0.0 : static_cast<double>(inliers) / static_cast<double>(used.size());
    result.rmse_m = inliers > 0 ? std::sqrt(sq / static_cast<double>(inliers)) : 0.0;
    if (inliers < 6)
      return AlgorithmFailed("ICP found " + std::to_string(inliers) + " correspondences within " +
                             std::to_string(options.max_correspondence_distance_m) +
                             " m (needs 6); give a transform closer to the GT frame or a larger distance");
    // Small damping keeps the solve defined for degenerate geometry (e.g. a single plane).
    h += 1e-9 * h.trace() * Eigen::Matrix<double, 6, 6>::Identity();
    const Eigen::Matrix<double, 6, 1> delta = -h.ldlt().solve(g);
    const Eigen::Vector3d w = delta.head<3>();
    const double angle = w.norm();
    const Eigen::Matrix3d dr =
        angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
    rot = dr * rot;
    trans = dr * trans + delta.tail<3>();
    if (delta.tail<3>().norm() < options.convergence_translation_m && angle < options.convergence_rotation_rad) {
      result.converged = true;
      break;
    }
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(rot, Eigen::ComputeFullU | Eigen::ComputeFullV);
  rot = svd.matrixU() * svd.matrixV().transpose();
  result.target_from_source = Rigid3d(Eigen::Quaterniond(rot), trans);
  return result;
}

std::vector<bool> InsideBox(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& min,
                            const Eigen::Vector3f& max, double margin_m) {
  const Eigen::Vector3f lo = min.array() - static_cast<float>(margin_m);
  const Eigen::Vector3f hi = max.array() + static_cast<float>(margin_m);
  std::vector<bool> inside(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    inside[i] = (points[i].array() >= lo.array()).all() && (points[i].array() <= hi.array()).all();
  return inside;
}

namespace {

// Grid index of p (floor(p / voxel) per axis) when it lies in the key range (grown by `margin`
// voxels on both sides), else false (also for non-finite points).
bool GridIndex(const Eigen::Vector3f& p, double inv, int margin, Eigen::Matrix<int64_t, 3, 1>* g) {
  const double lo = -static_cast<double>(kVoxelKeyRange) + margin, hi = static_cast<double>(kVoxelKeyRange) - margin;
  for (int axis = 0; axis < 3; ++axis) {
    const double v = std::floor(p[axis] * inv);
    if (!(v >= lo && v < hi)) return false;
    (*g)[axis] = static_cast<int64_t>(v);
  }
  return true;
}

uint64_t MaskKey(int64_t x, int64_t y, int64_t z) {
  const auto c = [](int64_t v) { return static_cast<uint64_t>(v + kVoxelKeyRange); };
  return (c(x) << 42) | (c(y) << 21) | c(z);
}

}  // namespace

Status VoxelMask::AddPoints(const std::vector<Eigen::Vector3f>& points, int dilation) {
  Status st;
  if (dilation < 0 || dilation > kMaxDilation)
    st = InvalidArgument("observed-voxel dilation must be in [0, " + std::to_string(kMaxDilation) + "] voxels, got " +
                         std::to_string(dilation));
  const double inv = 1.0 / voxel_size_m_;
  std::vector<Eigen::Matrix<int64_t, 3, 1>> cells;
  cells.reserve(st.ok() ? points.size() : 0);
  for (size_t i = 0; i < points.size() && st.ok(); ++i) {
    const Eigen::Vector3f& p = points[i];
    if (!p.allFinite()) continue;  // e.g. invalid depth written as NaN: marks nothing
    cells.emplace_back();
    if (!GridIndex(p, inv, dilation, &cells.back()))
      st = InvalidArgument("observed voxel size " + internal::ShortText(voxel_size_m_) + " m: the grid index of point " +
                           std::to_string(i) + " (" + internal::ShortText(p.x()) + ", " + internal::ShortText(p.y()) + ", " + internal::ShortText(p.z()) +
                           ") grown by " + std::to_string(dilation) + " voxels is outside the 21-bit key range (+-" +
                           std::to_string(kVoxelKeyRange) + " voxels); use a larger voxel or crop the input");
  }
  if (!st.ok()) {
    if (status_.ok()) status_ = st;
    return st;
  }
  for (const auto& c : cells)
    for (int dx = -dilation; dx <= dilation; ++dx)
      for (int dy = -dilation; dy <= dilation; ++dy)
        for (int dz = -dilation; dz <= dilation; ++dz) keys_.insert(MaskKey(c.x() + dx, c.y() + dy, c.z() + dz));
  return Status::Ok();
}

Status VoxelMask::AddDepthImage(const Camera& camera, const DepthImage& depth, const Rigid3d& world_from_cam,
                                int pixel_stride, int dilation, double max_depth_m) {
  const int step = std::max(1, pixel_stride);
  std::vector<Eigen::Vector3f> points;
  for (int y = 0; y < depth.height(); y += step)
    for (int x = 0; x < depth.width(); x += step) {
      const float z = depth.at(x, y);
      if (!(z > 0) || !std::isfinite(z) || (max_depth_m > 0 && z > max_depth_m)) continue;
      const auto p = camera.Backproject(Eigen::Vector2d(x, y), z);
      if (p) points.push_back((world_from_cam * *p).cast<float>());
    }
  return AddPoints(points, dilation);
}

bool VoxelMask::Contains(const Eigen::Vector3f& p) const {
  Eigen::Matrix<int64_t, 3, 1> g;
  if (!GridIndex(p, 1.0 / voxel_size_m_, 0, &g)) return false;
  return keys_.count(MaskKey(g.x(), g.y(), g.z())) > 0;
}

}  // namespace semslam::eval
