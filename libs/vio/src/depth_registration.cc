#include "semslam/vio/depth_registration.h"

#include <cmath>

namespace semslam::vio {

DepthImage RegisterDepthToColor(const DepthImage& depth, const Camera& depth_camera, const Camera& color_camera,
                                const Rigid3d& color_from_depth) {
  DepthImage out(color_camera.width, color_camera.height, 1, 0.0f);
  if (depth.empty()) return out;
  const Eigen::Matrix3d R = color_from_depth.rotation.toRotationMatrix();
  const Eigen::Vector3d t = color_from_depth.translation;
  const bool pinhole = !color_camera.HasDistortion();
  for (int v = 0; v < depth.height(); ++v) {
    for (int u = 0; u < depth.width(); ++u) {
      const float z = depth.at(u, v);
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p((u - depth_camera.cx) / depth_camera.fx * z, (v - depth_camera.cy) / depth_camera.fy * z,
                              z);
      const Eigen::Vector3d q = R * p + t;
      if (q.z() <= 0) continue;
      double cu, cv;
      if (pinhole) {  // Camera::Project's arithmetic without its distortion and Jacobian branches
        const double inv_z = 1.0 / q.z();
        cu = color_camera.fx * (q.x() * inv_z) + color_camera.cx;
        cv = color_camera.fy * (q.y() * inv_z) + color_camera.cy;
      } else {
        const auto uv = color_camera.Project(q);
        if (!uv) continue;
        cu = uv->x();
        cv = uv->y();
      }
      // Round to nearest; negative values are outside the image either way.
      if (!(cu > -0.5 && cv > -0.5)) continue;
      const int x = static_cast<int>(cu + 0.5), y = static_cast<int>(cv + 0.5);
      if (!out.Contains(x, y)) continue;
      float& d = out.at(x, y);
      if (d == 0 || q.z() < d) d = static_cast<float>(q.z());
    }
  }
  // Close single-pixel holes left by the resampling between two similar neighbours.
  DepthImage filled = out;
  for (int y = 1; y + 1 < out.height(); ++y) {
    for (int x = 1; x + 1 < out.width(); ++x) {
      if (out.at(x, y) > 0) continue;
      const float pairs[2][2] = {{out.at(x - 1, y), out.at(x + 1, y)}, {out.at(x, y - 1), out.at(x, y + 1)}};
      for (const auto& p : pairs) {
        if (p[0] > 0 && p[1] > 0 && std::abs(p[0] - p[1]) < 0.03f * std::min(p[0], p[1])) {
          filled.at(x, y) = 0.5f * (p[0] + p[1]);
          break;
        }
      }
    }
  }
  return filled;
}

}  // namespace semslam::vio
