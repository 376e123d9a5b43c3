// Surface sampling and voxel downsampling, so that reconstruction metrics do not depend on how a
// surface is tessellated or how densely a cloud was captured.
#pragma once

#include <cstdint>
#include <vector>

#include "semslam/core/mesh.h"
#include "semslam/core/status.h"

namespace semslam::eval {

// Hard limit of max_samples (and of any sample count): sample and point indices are 32-bit.
constexpr size_t kMaxSurfaceSamples = 2'000'000'000;

struct SurfaceSamplingOptions {
  // Expected number of samples per square metre of surface (default: one per cm^2).
  double density_per_m2 = 10000.0;
  // Seed of the random generator; the same mesh and options always give the same samples.
  uint64_t seed = 0;
  // Refuses to produce more samples than this (protects against a density typo, or a mesh in
  // millimetres read as metres): checked on area * density before anything is allocated. At most
  // kMaxSurfaceSamples.
  size_t max_samples = 100'000'000;

  Status Check() const;
};

// Samples a triangle mesh uniformly by area. Each triangle receives floor(area * density + u)
// samples (u uniform in [0,1), so the count is unbiased and stratified per triangle), placed
// uniformly inside it by a randomly shifted low-discrepancy sequence (Roberts' R2, folded into
// the triangle), so that metrics converge fast and do not depend on the tessellation. The samples carry the face
// normal, the face label (or, without face labels, the label of the triangle's vertex nearest to the sample), the
// colour of that vertex and, in *face_of_sample when given, the index of the triangle they lie on. Fails when the mesh
// has no faces, invalid indices, a face with a non-finite vertex, or when area * density exceeds max_samples.
Expected<PointCloud> SampleMeshSurface(const Mesh& mesh, const SurfaceSamplingOptions& options,
                                       std::vector<uint32_t>* face_of_sample = nullptr);

// Grid indices of the voxel grids here (VoxelDownsample, VoxelMask): 21 bits per axis, so
// floor(p / voxel) must lie in [-kVoxelKeyRange, kVoxelKeyRange) on every axis (+-10.5 km at 1 cm).
constexpr int64_t kVoxelKeyRange = int64_t{1} << 20;

// Voxel-grid downsampling: one point per occupied voxel of size voxel_size_m (grid anchored at
// the origin), at the centroid of the points in it; normals averaged and re-normalized, colours
// averaged, labels and instances by majority (ties to the smaller id), confidences averaged.
// voxel_size_m <= 0 returns the cloud unchanged (faces dropped). Output order is deterministic.
// Fails (kInvalidArgument, naming the voxel size and the point) when a point's grid index is
// outside the key range (points would alias into one voxel) or the point is not finite.
Expected<PointCloud> VoxelDownsample(const PointCloud& cloud, double voxel_size_m);

}  // namespace semslam::eval
