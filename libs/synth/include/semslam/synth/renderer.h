// CPU renderer: z-buffer rasterization of the scene's triangles (multi-threaded with TBB over
// row bands), then per-pixel exact shading: the depth of a pixel is the double-precision
// intersection of its ray with the plane of the visible triangle, so depth is exact up to float
// storage. Colour, z-depth (metres), class and instance images at any pinhole intrinsics; lens
// distortion (radtan / equidistant) by rasterizing an undistorted canvas that covers the
// distorted field of view and casting each output pixel's exact ray against the triangle seen
// at its nearest canvas pixel. RenderMesh draws a core Mesh with per-vertex colour through the
// same rasterizer (pictures of reconstructions).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/mesh.h"
#include "semslam/core/rigid3.h"
#include "semslam/synth/scene.h"

namespace semslam::synth {

constexpr uint32_t kNoFace = std::numeric_limits<uint32_t>::max();

struct RenderOptions {
  double near_m = 0.02;      // near clipping plane (z in the camera frame)
  bool color = true;         // shade colour (depth, labels, instances are always produced)
  bool incidence = false;    // also fill RenderedFrame::cos_incidence
};

struct RenderedFrame {
  ColorImage color;            // RGB; black where nothing is hit
  DepthImage depth;            // z-depth in metres, 0 where nothing is hit
  LabelImage labels;           // class id, 0 where nothing is hit
  LabelImage instances;        // instance id (16-bit), 0 where nothing is hit
  Image<uint32_t> faces;       // visible face index, kNoFace where nothing is hit
  Image<float> cos_incidence;  // |cos| of the angle between the ray and the surface normal (optional)
};

// A camera prepared for rendering: the normalized ray (x/z, y/z) of every pixel when the camera
// has distortion, and the undistorted canvas the rasterizer draws into.
class RenderCamera {
 public:
  explicit RenderCamera(const Camera& camera);
  const Camera& camera() const { return camera_; }
  const Camera& canvas() const { return canvas_; }
  bool distorted() const { return distorted_; }
  // Normalized ray of pixel (x, y); false when the pixel has no valid undistortion.
  bool Ray(int x, int y, double* xn, double* yn) const;

 private:
  Camera camera_;
  Camera canvas_;
  bool distorted_ = false;
  std::vector<double> rays_;  // 2 per pixel when distorted; NaN for invalid pixels
};

class Renderer {
 public:
  // Keeps a reference to `scene`, which must outlive the renderer.
  explicit Renderer(const Scene& scene);

  RenderedFrame Render(const RenderCamera& camera, const Rigid3d& world_from_cam,
                       const RenderOptions& options = {}) const;
  // Same, reusing the buffers of *out (no page faults for fresh memory on every frame).
  void RenderInto(const RenderCamera& camera, const Rigid3d& world_from_cam, const RenderOptions& options,
                  RenderedFrame* out) const;

  const Scene& scene() const { return scene_; }

 private:
  const Scene& scene_;
  std::vector<Eigen::Vector3d> normals_;  // per face, unit
  std::vector<double> offsets_;           // n . x = offset on the face's plane
};

// Naive reference renderer (the benchmark's peer and a test oracle): single-threaded, for every
// pixel every triangle is intersected (Moller-Trumbore in double), nearest hit wins. Same outputs
// and shading as Renderer.
RenderedFrame RenderReference(const Scene& scene, const Camera& camera, const Rigid3d& world_from_cam,
                              const RenderOptions& options = {});

// A core Mesh (a reconstruction, a scene mesh read from PLY) drawn by the same rasterizer as
// Renderer, for pictures: per-vertex colour (perspective-correct interpolation; default_color
// without colours) times a head-light shade per face, ambient + (1 - ambient) * |cos| of the angle
// between the face normal and the ray to its centroid. Faces are clipped at near_m.
struct MeshRenderOptions {
  double near_m = 0.02;                                 // near clipping plane (z in the camera frame)
  double ambient = 0.25;                                // shade of a face seen edge-on
  std::array<uint8_t, 3> background{255, 255, 255};     // where nothing is hit
  std::array<uint8_t, 3> default_color{200, 200, 200};  // for meshes without vertex colours
};

struct MeshRender {
  ColorImage color;  // RGB, background where nothing is hit
  DepthImage depth;  // z-depth in metres, 0 where nothing is hit
};

// camera: pinhole (no distortion); the mesh must be valid (Mesh::Validate).
MeshRender RenderMesh(const Mesh& mesh, const Camera& camera, const Rigid3d& world_from_cam,
                      const MeshRenderOptions& options = {});

}  // namespace semslam::synth
