// One posed grey image for multi-view stereo: intensities in [0, 1], a pinhole camera (no
// distortion) and world_from_cam (camera axes x right, y down, z forward).
#pragma once

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/rigid3.h"

namespace semslam::mvs {

struct MvsImage {
  Image<float> gray;  // 1 channel, [0, 1]
  Camera camera;
  Rigid3d world_from_cam;
};

// Grey float image in [0, 1] from an RGB (3 channels) or grey (1 channel) 8-bit image.
Image<float> GrayFloat(const Image<uint8_t>& image);

// Per-pixel depth search interval [min_depth(x, y), max_depth(x, y)] in metres (z-depth).
struct DepthDomain {
  Image<float> min_depth;
  Image<float> max_depth;
};

// The same interval [min_depth_m, max_depth_m] at every pixel.
DepthDomain GlobalDomain(int width, int height, double min_depth_m, double max_depth_m);

}  // namespace semslam::mvs
