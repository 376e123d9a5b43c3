// Fusion of filtered depth maps into one point cloud with normals and colour (COLMAP's
// stereo_fusion is the model). Every valid pixel not yet fused starts a cluster as its reference:
// its point X_r (back-projected), world normal n_r. A breadth-first traversal projects each point
// accepted into the cluster into the neighbour views of its view; the pixel q it lands on (rounded)
// in view j joins when it is valid, not yet fused, and agrees with the reference:
//   |z_j(X_r) - d_j(q)| <= max_relative_depth_error * d_j(q)   (depth of X_r in view j),
//   |project_j(X_r) - q| <= max_reprojection_px,
//   angle(n_r, n_j(q)) <= max_normal_angle_deg                  (skipped where a normal is 0).
// At most max_traversal_depth steps from the reference; a cluster of at least min_num_pixels pixels
// becomes one point: the mean position, the mean normal (normalised) and the mean colour. Every
// pixel joins at most one cluster (kept or not), so the cloud has no duplicates.
#pragma once

#include <vector>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/mesh.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::mvs {

struct FusionOptions {
  int min_num_pixels = 3;
  double max_reprojection_px = 2.0;
  double max_relative_depth_error = 0.01;
  double max_normal_angle_deg = 30.0;  // COLMAP: 10; PatchMatch normals here are noisier (docs/tools/mvs_depth.md)
  int max_traversal_depth = 100;
  int neighbour_keyframes = 3;  // views a view's points are projected into: this many keyframes either side
  Status Check() const;
};

struct FusionView {
  DepthImage depth;     // z-depth in metres, 0 = none
  Image<float> normal;  // 3 channels, unit normal in the camera frame; empty or 0 = unknown
  ColorImage color;     // 3 channels RGB, same size as depth; empty = grey 128
  Camera camera;        // pinhole
  Rigid3d world_from_cam;
  std::vector<size_t> neighbours;  // indices into the view list
};

// Neighbours of view k: the views within neighbour_keyframes positions of k in the list.
void SetSequenceNeighbours(std::vector<FusionView>* views, int neighbour_keyframes);

// The fused cloud (vertices, normals, colors).
Expected<PointCloud> FuseDepthMaps(const std::vector<FusionView>& views, const FusionOptions& options);

}  // namespace semslam::mvs
