// Renders a PLY mesh to a PNG with synth::RenderMesh (the synthetic-data rasterizer: z-buffer,
// per-vertex colour with a head-light Lambert shade), for the pictures in docs/.
//   render_mesh_png MESH.ply OUT.png [width height] [azimuth_deg elevation_deg] [zoom]
// The camera looks at the centre of the mesh's bounds from the given direction (y up is taken
// as the mesh's -y, the camera convention of RGB-D datasets), with a 45 degree vertical field of
// view that fits the bounding sphere (zoom > 1 moves closer).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <Eigen/Geometry>

#include "semslam/io/image_io.h"
#include "semslam/io/ply.h"
#include "semslam/synth/renderer.h"

namespace {

// world_from_cam of a camera at `eye` looking at `target`, image y along -up.
semslam::Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);  // image y down
  Eigen::Matrix3d world_from_cam_rotation;
  world_from_cam_rotation << x, y, z;
  return semslam::Rigid3d(Eigen::Quaterniond(world_from_cam_rotation), eye);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: render_mesh_png MESH.ply OUT.png [width height] [azimuth_deg elevation_deg] [zoom]\n");
    return 2;
  }
  const int width = argc > 4 ? std::atoi(argv[3]) : 1280, height = argc > 4 ? std::atoi(argv[4]) : 960;
  const double az = (argc > 6 ? std::atof(argv[5]) : 30.0) * M_PI / 180.0;
  const double el = (argc > 6 ? std::atof(argv[6]) : 35.0) * M_PI / 180.0;
  const double zoom = argc > 7 ? std::atof(argv[7]) : 1.0;
  if (width < 1 || height < 1 || !(zoom > 0)) {
    std::fprintf(stderr, "render_mesh_png: error: width and height must be >= 1 and zoom > 0\n");
    return 2;
  }
  auto mesh = semslam::io::ReadPly(argv[1]);
  if (!mesh.ok()) {
    std::fprintf(stderr, "render_mesh_png: error: %s\n", mesh.status().message().c_str());
    return 2;
  }
  Eigen::Vector3f lo, hi;
  if (!mesh->Bounds(&lo, &hi) || mesh->faces.empty()) {
    std::fprintf(stderr, "render_mesh_png: error: %s has no faces\n", argv[1]);
    return 2;
  }
  const Eigen::Vector3d center = (0.5 * (lo + hi)).cast<double>();
  const double radius = 0.5 * (hi - lo).cast<double>().norm();
  // Up is -y (camera convention of the datasets); view direction from azimuth/elevation.
  const Eigen::Vector3d up(0, -1, 0);
  const Eigen::Vector3d fwd_h(std::sin(az), 0, std::cos(az));
  const Eigen::Vector3d dir = (std::cos(el) * fwd_h + std::sin(el) * up).normalized();  // centre -> eye
  const double fov = 45.0 * M_PI / 180.0;
  const double dist = radius / std::sin(fov / 2) / zoom;
  const double f = 0.5 * height / std::tan(fov / 2);
  // Principal point at the image centre (pixel centres at integer coordinates).
  const auto camera = semslam::Camera::Pinhole(width, height, f, f, 0.5 * width - 0.5, 0.5 * height - 0.5);
  semslam::synth::MeshRenderOptions options;
  options.near_m = 1e-3;
  const auto render = semslam::synth::RenderMesh(*mesh, camera, LookAt(center + dir * dist, center, up), options);
  const auto s = semslam::io::WriteColorImage(argv[2], render.color);
  if (!s.ok()) {
    std::fprintf(stderr, "render_mesh_png: error: %s\n", s.message().c_str());
    return 2;
  }
  return 0;
}
