// COLMAP sparse models (cameras, images, points3D) in text (.txt) and binary (.bin) form.
// COLMAP stores cam_from_world per image (qvec w-first, tvec).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::io {

struct ColmapCamera {
  uint32_t camera_id = 0;
  std::string model;  // "PINHOLE", "SIMPLE_RADIAL", "OPENCV", ...
  uint64_t width = 0, height = 0;
  std::vector<double> params;
};

struct ColmapImage {
  uint32_t image_id = 0;
  Rigid3d cam_from_world;
  uint32_t camera_id = 0;
  std::string name;
  std::vector<Eigen::Vector2d> points2d;
  std::vector<int64_t> point3d_ids;  // -1 when the keypoint has no 3D point
};

struct ColmapTrackElement {
  uint32_t image_id = 0;
  uint32_t point2d_idx = 0;
};

struct ColmapPoint3D {
  uint64_t point3d_id = 0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<uint8_t, 3> rgb{0, 0, 0};
  double error = 0;
  std::vector<ColmapTrackElement> track;
};

struct ColmapModel {
  std::map<uint32_t, ColmapCamera> cameras;
  std::map<uint32_t, ColmapImage> images;
  std::map<uint64_t, ColmapPoint3D> points3d;
};

// Reads a model folder holding cameras/images/points3D as .bin or .txt (binary preferred).
Expected<ColmapModel> ReadColmapModel(const std::filesystem::path& dir);
Status WriteColmapModel(const std::filesystem::path& dir, const ColmapModel& model, bool binary);

// COLMAP's pixel coordinates put the centre of the top-left pixel at (0.5, 0.5), semslam's at
// (0, 0): the principal point differs by 0.5. PINHOLE (fx fy cx cy) and SIMPLE_PINHOLE (f cx cy)
// convert; any other model is an error that says to run `colmap image_undistorter` first (`where`
// names the file in the message).
Expected<Camera> PinholeFromColmapCamera(const ColmapCamera& camera, const std::string& where);
// A PINHOLE camera of a pinhole `camera` (its distortion must be zero).
ColmapCamera ColmapCameraFromPinhole(const Camera& camera, uint32_t camera_id);

// COLMAP's dense arrays (stereo/depth_maps/<image>.{photometric,geometric}.bin, normal_maps/...):
// the text header "width&height&channels&", then width * height * channels little-endian float32,
// channel by channel, each row-major (COLMAP's mvs::Mat). Depth: z-depth, 0 = none; normals: 3
// channels in the camera frame. Reading checks that the header's size matches the file's exactly.
Expected<Image<float>> ReadColmapDenseArray(const std::filesystem::path& path);
Status WriteColmapDenseArray(const std::filesystem::path& path, const Image<float>& image);

}  // namespace semslam::io
