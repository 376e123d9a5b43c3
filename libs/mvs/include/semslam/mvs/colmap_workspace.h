// COLMAP workspaces for mvs_depth: reading the input as `colmap image_undistorter` leaves it, and
// writing COLMAP's dense layout so `colmap stereo_fusion` / `poisson_mesher` run on mvs_depth's
// maps. docs/tools/mvs_depth.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/mesh.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::mvs {

struct ColmapWorkspaceImage {
  std::string name;              // the model's image name (relative to images/)
  std::filesystem::path path;    // dir/images/<name>
  Rigid3d world_from_cam;
};

// A distorted COLMAP camera undistorted into the pinhole camera of the same fx, fy, cx, cy (no new
// camera matrix, no cropping: pixels whose distorted position falls outside the image are black).
struct ColmapUndistortion {
  std::string model;                 // SIMPLE_RADIAL, RADIAL, OPENCV or FULL_OPENCV
  std::vector<double> coefficients;  // OpenCV's k1 k2 p1 p2 [k3 k4 k5 k6] (SIMPLE_RADIAL: k 0 0 0; RADIAL: k1 k2 0 0)
  Image<float> map_x, map_y;  // per pinhole pixel: its position in the distorted image (pixel centres at integers)
  bool active() const { return !map_x.empty(); }
};

struct ColmapWorkspace {
  std::filesystem::path dir;
  std::filesystem::path model_dir;        // dir/sparse, dir/sparse/0 or dir itself
  Camera camera;                          // pinhole (the undistorted one); every image shares it
  ColmapUndistortion undistortion;        // active for SIMPLE_RADIAL / RADIAL / OPENCV / FULL_OPENCV cameras
  std::vector<ColmapWorkspaceImage> images;  // sorted by name
  std::vector<Eigen::Vector3d> points;    // points3D (world)
};

// Reads dir/sparse/{cameras,images,points3D}.{bin,txt} (or dir/sparse/0/, or dir/ itself) and
// checks that dir/images/ exists. Cameras must be PINHOLE, SIMPLE_PINHOLE, or SIMPLE_RADIAL /
// RADIAL / OPENCV / FULL_OPENCV (undistorted through the model: `undistortion`, cv::initUndistortRectifyMap;
// any other model is an error saying to run image_undistorter) and identical across images
// (mvs_depth uses one camera).
Expected<ColmapWorkspace> ReadColmapWorkspace(const std::filesystem::path& dir);

// An image of the workspace (RGB or grey as stored), undistorted (cv::remap, bilinear) when the
// workspace's camera is distorted.
Expected<ColorImage> ReadColmapWorkspaceImage(const ColmapWorkspace& ws, const std::filesystem::path& path);

// The frame name of an image name: without its extension, '/' and '\' replaced by '_'.
std::string ColmapFrameName(const std::string& image_name);

struct ColmapDenseView {
  std::string image_name;              // under images/ and in sparse/
  DepthImage photometric;              // after the cost limit
  DepthImage geometric;                // after geometric consistency
  Image<float> normal;                 // 3 channels, camera frame
  Camera camera;
  Rigid3d world_from_cam;
  std::filesystem::path source_image;  // linked (copied where a link fails) as images/<image_name>, or
  ColorImage color;                    // written as images/<image_name> (PNG) when source_image is empty
};

// COLMAP's dense workspace under `out`: images/<name>; sparse/{cameras,images,points3D}.txt with the
// views (one PINHOLE camera whose principal point is semslam's, unshifted: COLMAP's dense stage puts
// depth-map pixel centres at integer coordinates, unlike its sparse stage) and, as points3D, every n-th point of `cloud` (at most max_points) with
// the views whose geometric depth agrees with it (within 1 %) as its track, so that stereo_fusion
// finds the overlapping images; stereo/depth_maps/<name>.{photometric,geometric}.bin,
// stereo/normal_maps/<name>.{photometric,geometric}.bin, stereo/fusion.cfg (the names) and
// stereo/patch-match.cfg (each name with "__auto__, 20").
Status WriteColmapDenseWorkspace(const std::filesystem::path& out, const std::vector<ColmapDenseView>& views,
                                 const PointCloud& cloud, size_t max_points);

}  // namespace semslam::mvs
