// Bringing a reconstruction into the GT frame: a rigid or Sim(3) transform read from a 4x4 matrix
// file, point-to-plane ICP refinement, and crops (GT bounding box + margin, observed-voxel mask).
#pragma once

#include <cstdint>
#include <filesystem>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/mesh.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"
#include "semslam/eval/reconstruction_distance.h"
#include "semslam/io/transform_io.h"

namespace semslam::eval {

// Transform files (gt_from_rec: reconstruction points into the GT frame) have one codec,
// io/transform_io.h, shared with eval_ate's alignment.txt and fuse_tsdf --transform.
using io::CheckSimilarity;
using io::ReadTransformFile;
// p -> m * p for vertices; normals are rotated.
void TransformMesh(const Eigen::Matrix4d& m, Mesh* mesh);

struct IcpOptions {
  // Pairs farther apart than this are not used (metres). Must be > 0.
  double max_correspondence_distance_m = 0.1;
  int max_iterations = 30;
  // Stops when an update moves less than this (translation, metres) and rotates less than
  // convergence_rotation_rad.
  double convergence_translation_m = 1e-5;
  double convergence_rotation_rad = 1e-6;
  // Source points used per iteration (an evenly strided subset when there are more).
  size_t max_source_points = 200000;

  Status Check() const;
};

struct IcpResult {
  Rigid3d target_from_source;  // refinement to left-multiply onto the source
  int iterations = 0;
  bool converged = false;
  double inlier_fraction = 0;  // share of used source points with a correspondence, last iteration
  double rmse_m = 0;           // point-to-plane RMS over the inliers, last iteration
};

// Point-to-plane ICP (linearized rotation, Gauss-Newton) of `source` points onto `target`, which
// must have been built with normals. Fails (kAlgorithmFailed) when fewer than 6 correspondences
// are found within the distance.
Expected<IcpResult> RefinePointToPlane(const std::vector<Eigen::Vector3f>& source, const SurfaceDistance& target,
                                       const IcpOptions& options);

// Points inside [min - margin, max + margin] on every axis.
std::vector<bool> InsideBox(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& min,
                            const Eigen::Vector3f& max, double margin_m);

// Observed space as a set of voxels (grid anchored at the origin; 21-bit grid indices per axis,
// kVoxelKeyRange in reconstruction_sampling.h).
class VoxelMask {
 public:
  // Largest `dilation` (voxels): (2 * dilation + 1)^3 voxels are marked per point.
  static constexpr int kMaxDilation = 16;

  explicit VoxelMask(double voxel_size_m) : voxel_size_m_(voxel_size_m) {}
  // Marks the voxels holding these points, grown by `dilation` voxels in every direction
  // (non-finite points mark nothing). Fails (kInvalidArgument, naming the voxel size and the
  // point; nothing of this call is marked) when a point's grown grid index lies outside the 21-bit
  // key range, or when dilation is outside [0, kMaxDilation]. The first failure stays in status().
  Status AddPoints(const std::vector<Eigen::Vector3f>& points, int dilation = 0);
  // Marks the voxels of every `pixel_stride`-th valid pixel of a depth image (metres, z-depth)
  // back-projected with world_from_cam, grown by `dilation`: the surface this frame observed.
  // Depths above max_depth_m (when > 0) are skipped. Fails as AddPoints does.
  Status AddDepthImage(const Camera& camera, const DepthImage& depth, const Rigid3d& world_from_cam, int pixel_stride,
                       int dilation = 0, double max_depth_m = 0);
  // False for points outside the key range (they cannot have been marked).
  bool Contains(const Eigen::Vector3f& p) const;
  size_t size() const { return keys_.size(); }
  double voxel_size_m() const { return voxel_size_m_; }
  // OK, or the first failure of AddPoints / AddDepthImage (a mask that lost points).
  const Status& status() const { return status_; }

 private:
  double voxel_size_m_;
  std::unordered_set<uint64_t> keys_;
  Status status_;
};

}  // namespace semslam::eval
