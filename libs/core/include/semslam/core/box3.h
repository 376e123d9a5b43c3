// Gravity-aligned oriented 3D boxes (the object map's and the object metrics' box): a centre,
// full extents along the box's own axes, and a yaw about the world's up axis (+z). Boxes of the
// object map (map_objects), of ground truth (the generator's gt_objects.json) and of tracks
// (tracks.txt) are all this type; IoU and orientation error are defined once, here.
#pragma once

#include <array>

#include <Eigen/Core>

namespace semslam {

struct OrientedBox3 {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  // Full extents along the box's x axis (world x rotated by yaw about +z), its y axis, and world z.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double yaw = 0;  // radians; the box's x axis is (cos yaw, sin yaw, 0)

  bool IsValid() const;  // finite, sizes >= 0
  double Volume() const { return size.x() * size.y() * size.z(); }
  // Footprint corners in the xy plane, counter-clockwise.
  std::array<Eigen::Vector2d, 4> FootprintCorners() const;
  // The 8 corners: the footprint at the bottom (z = center.z - size.z / 2), then at the top.
  std::array<Eigen::Vector3d, 8> Corners() const;
};

// Area of the intersection of two boxes' footprints (convex polygon clipping).
double FootprintIntersectionArea(const OrientedBox3& a, const OrientedBox3& b);
// Volume of the intersection: footprint intersection area times the overlap in z.
double IntersectionVolume(const OrientedBox3& a, const OrientedBox3& b);
// Intersection over union of the volumes; 0 when the union is empty.
double BoxIoU(const OrientedBox3& a, const OrientedBox3& b);
// Orientation error of two yaws for boxes, which are symmetric under a half turn: the absolute
// difference modulo pi, in [0, pi/2].
double BoxYawError(double yaw_a, double yaw_b);
// The yaw of the box's longer horizontal axis: a box of size (a, b) at yaw t is the box (b, a) at
// t + pi/2, so a yaw alone is ambiguous by a quarter turn; the long axis is not.
double LongAxisYaw(const OrientedBox3& box);
// Orientation error of two boxes: BoxYawError of their long-axis yaws, in [0, pi/2].
double BoxOrientationError(const OrientedBox3& a, const OrientedBox3& b);

}  // namespace semslam
