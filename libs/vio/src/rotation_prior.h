// Whole-image rotation between consecutive frames from small blurry images (Klein & Murray,
// "Improving the agility of keyframe-based SLAM", ECCV 2008; PTAM's SmallBlurryImage): each frame
// is reduced to about `width_px` columns and blurred; the rotation R (cur_from_prev, camera axes)
// whose homography K R K^-1 best maps the previous small image onto the current one is found by
// inverse-compositional Gauss-Newton on SO(3) (a brightness offset eliminated in closed form, Huber
// weights), coarse to fine over three levels (each half the size of the one before). The feature tracker uses it to predict KLT start
// positions when the rotation changes faster than constant image velocity assumes. Internal
// (OpenCV types), not installed.
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "semslam/core/camera.h"

namespace semslam::vio::internal {

struct RotationPriorOptions {
  int width_px = 80;        // columns of the finest small image
  int max_iterations = 15;  // Gauss-Newton iterations per level
  double huber_gray = 10.0; // Huber threshold on intensity residuals (8-bit units)
  double min_overlap = 0.4; // fraction of template pixels that must land inside the current image
};

// One frame's small blurry image pyramid (finest first) with the intrinsics of each level.
constexpr int kRotationPriorLevels = 3;
struct RotationPriorImage {
  cv::Mat level[kRotationPriorLevels];  // CV_32F, each level half the size of the one before
  double fx[kRotationPriorLevels] = {}, fy[kRotationPriorLevels] = {}, cx[kRotationPriorLevels] = {},
         cy[kRotationPriorLevels] = {};
  bool empty() const { return level[0].empty(); }
};

RotationPriorImage MakeRotationPriorImage(const cv::Mat& gray, const Camera& camera, const RotationPriorOptions& o);

struct RotationPriorResult {
  Eigen::Matrix3d cur_from_prev = Eigen::Matrix3d::Identity();
  double rms_gray = 0;  // robust RMS intensity residual at the solution (finest level)
  double overlap = 0;   // fraction of template pixels inside the current image
};

// The rotation from `prev` to `cur`, starting from the better (lower cost) of `guesses`;
// nullopt when the images do not overlap enough or the solution is worse than every guess.
std::optional<RotationPriorResult> AlignRotation(const RotationPriorImage& prev, const RotationPriorImage& cur,
                                                 const std::vector<Eigen::Matrix3d>& guesses,
                                                 const RotationPriorOptions& o);

}  // namespace semslam::vio::internal
