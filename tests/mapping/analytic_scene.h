// Analytic test scene for the mapping tests: a floor plane, a back wall and a box, rendered
// into exact depth / label / colour images by ray casting (the true surface is known).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/label_set.h"
#include "semslam/core/rigid3.h"
#include "semslam/mapping/integrator.h"

namespace semslam::mapping {

// ---- Analytic scene: a floor plane z = 0, a back wall x = 2.5 and a box on the floor -------------
struct Box {
  Eigen::Vector3d lo, hi;
  uint16_t label;
};

struct Scene {
  double wall_x = 2.5;
  Box box{{0.3, -0.3, 0.0}, {0.9, 0.3, 0.5}, indoor::kTable};

  // Ray-scene intersection: distance t along (unnormalized) dir, label of the primitive hit.
  bool Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t_out, uint16_t* label) const {
    double best = std::numeric_limits<double>::infinity();
    uint16_t best_label = 0;
    if (d.z() < 0) {
      const double t = -o.z() / d.z();
      if (t > 0 && t < best) best = t, best_label = indoor::kFloor;
    }
    if (d.x() > 0) {
      const double t = (wall_x - o.x()) / d.x();
      if (t > 0 && t < best) best = t, best_label = indoor::kWall;
    }
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    bool hit = true;
    for (int i = 0; i < 3 && hit; ++i) {
      if (std::abs(d[i]) < 1e-12) {
        if (o[i] < box.lo[i] || o[i] > box.hi[i]) hit = false;
        continue;
      }
      double a = (box.lo[i] - o[i]) / d[i], b = (box.hi[i] - o[i]) / d[i];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      if (t0 > t1) hit = false;
    }
    if (hit && t0 > 0 && t0 < best) best = t0, best_label = box.label;
    if (!std::isfinite(best)) return false;
    *t_out = best;
    *label = best_label;
    return true;
  }

  // Distance of p to the nearest of the box's 12 edges.
  double BoxEdgeDistance(const Eigen::Vector3d& p) const {
    double best = std::numeric_limits<double>::infinity();
    for (int axis = 0; axis < 3; ++axis)
      for (int c = 0; c < 4; ++c) {
        Eigen::Vector3d a, b;
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        a[axis] = box.lo[axis];
        b[axis] = box.hi[axis];
        a[u] = b[u] = (c & 1) ? box.hi[u] : box.lo[u];
        a[v] = b[v] = (c & 2) ? box.hi[v] : box.lo[v];
        const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        best = std::min(best, (p - (a + t * (b - a))).norm());
      }
    return best;
  }

  // Distance to the nearest box edge or to the floor-wall corner line (x = wall_x, z = 0).
  double EdgeDistance(const Eigen::Vector3d& p) const {
    return std::min(BoxEdgeDistance(p), std::hypot(p.x() - wall_x, p.z()));
  }

  // The class of the surface nearest to p (floor, wall or the box).
  uint16_t SurfaceLabel(const Eigen::Vector3d& p) const {
    const double floor = std::abs(p.z()), wall = std::abs(p.x() - wall_x);
    const Eigen::Vector3d c = 0.5 * (box.lo + box.hi), h = 0.5 * (box.hi - box.lo);
    const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
    const double to_box = std::abs(q.cwiseMax(0.0).norm() + std::min(0.0, q.maxCoeff()));
    if (to_box <= floor && to_box <= wall) return box.label;
    return floor <= wall ? indoor::kFloor : indoor::kWall;
  }

  // Unsigned distance of p to the nearest scene surface.
  double SurfaceDistance(const Eigen::Vector3d& p) const {
    double d = std::min(std::abs(p.z()), std::abs(p.x() - wall_x));
    // Box surface distance.
    const Eigen::Vector3d c = 0.5 * (box.lo + box.hi), h = 0.5 * (box.hi - box.lo);
    const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
    const double outside = q.cwiseMax(0.0).norm();
    const double inside = std::min(0.0, q.maxCoeff());
    d = std::min(d, std::abs(outside + inside));
    return d;
  }
};

struct RenderedFrame {
  DepthImage depth;
  LabelImage labels;
  ColorImage color;
  Camera camera;
  Rigid3d world_from_cam;
};

// Camera at `eye` looking at `target` (world z up); camera axes x right, y down, z forward.
inline Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return Rigid3d(Eigen::Quaterniond(r), eye);
}

inline RenderedFrame Render(const Scene& scene, const Rigid3d& world_from_cam, int width = 160, int height = 120) {
  RenderedFrame f;
  f.camera = Camera::Pinhole(width, height, 0.9 * width, 0.9 * width, (width - 1) / 2.0, (height - 1) / 2.0);
  f.world_from_cam = world_from_cam;
  f.depth = DepthImage(width, height, 1, 0.0f);
  f.labels = LabelImage(width, height, 1, 0);
  f.color = ColorImage(width, height, 3, 0);
  const Eigen::Matrix3d r = world_from_cam.rotation.toRotationMatrix();
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Eigen::Vector3d ray_cam((x - f.camera.cx) / f.camera.fx, (y - f.camera.cy) / f.camera.fy, 1.0);
      double t;
      uint16_t label;
      if (!scene.Intersect(world_from_cam.translation, r * ray_cam, &t, &label)) continue;
      f.depth.at(x, y) = static_cast<float>(t);  // ray_cam has z = 1: t is the z-depth
      f.labels.at(x, y) = label;
      const auto rgb = IndoorLabelSet().Color(label);
      for (int c = 0; c < 3; ++c) f.color.at(x, y, c) = rgb[c];
    }
  return f;
}

inline std::vector<Rigid3d> ViewPoses() {
  std::vector<Rigid3d> poses;
  for (int i = 0; i < 6; ++i) {
    const double a = -0.6 + 0.24 * i;
    const Eigen::Vector3d eye(0.6 - 1.6 * std::cos(a), 1.6 * std::sin(a), 1.2);
    poses.push_back(LookAt(eye, Eigen::Vector3d(0.8, 0.0, 0.2)));
  }
  return poses;
}

inline FrameInput InputOf(const RenderedFrame& f, bool with_labels = false) {
  FrameInput in;
  in.depth = &f.depth;
  in.color = &f.color;
  in.camera = f.camera;
  in.world_from_cam = f.world_from_cam;
  if (with_labels) in.labels = &f.labels;
  return in;
}

}  // namespace semslam::mapping
