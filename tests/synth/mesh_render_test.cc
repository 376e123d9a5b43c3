// RenderMesh (a core Mesh through the synth rasterizer) against analytic geometry, against
// Renderer on the same scene, and its color interpolation and shading rules.
#include <cmath>

#include <gtest/gtest.h>

#include "semslam/core/check.h"
#include "semslam/synth/renderer.h"
#include "semslam/synth/synth.h"

namespace semslam::synth {
namespace {

using Eigen::Vector3f;

// Quad a-b-c-d as two triangles, one color per vertex.
void AddQuad(Mesh* m, const Vector3f& a, const Vector3f& b, const Vector3f& c, const Vector3f& d,
             const std::array<std::array<uint8_t, 3>, 4>& colors) {
  const auto base = static_cast<uint32_t>(m->vertices.size());
  for (const Vector3f& v : {a, b, c, d}) m->vertices.push_back(v);
  for (const auto& c4 : colors) m->colors.push_back(c4);
  m->faces.push_back({base, base + 1, base + 2});
  m->faces.push_back({base, base + 2, base + 3});
}

// A square of half size h at depth z, facing the camera (identity pose), in one color.
Mesh Square(float h, float z, std::array<uint8_t, 3> color) {
  Mesh m;
  AddQuad(&m, {-h, -h, z}, {h, -h, z}, {h, h, z}, {-h, h, z}, {color, color, color, color});
  return m;
}

const Camera kCamera = Camera::Pinhole(64, 48, 50, 50, 31.5, 23.5);

TEST(RenderMesh, DepthAndCoverageOfAFrontoParallelSquare) {
  MeshRenderOptions o;
  o.ambient = 1.0;  // unshaded: the vertex color itself
  const MeshRender r = RenderMesh(Square(0.5f, 2.0f, {10, 120, 250}), kCamera, Rigid3d::Identity(), o);
  ASSERT_EQ(r.color.width(), 64);
  ASSERT_EQ(r.depth.height(), 48);
  int hit = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      // The square covers |x - cx| <= fx * h / z = 12.5 pixels, likewise in y.
      const double u = std::abs(x - kCamera.cx), v = std::abs(y - kCamera.cy);
      if (u > 12.6 || v > 12.6) {
        EXPECT_EQ(r.depth.at(x, y), 0.f) << x << "," << y;
        EXPECT_EQ(r.color.at(x, y, 0), 255) << x << "," << y;  // background
        continue;
      }
      if (u > 12.4 || v > 12.4) continue;  // the border itself
      ++hit;
      EXPECT_NEAR(r.depth.at(x, y), 2.0, 1e-6) << x << "," << y;
      EXPECT_EQ(r.color.at(x, y, 0), 10);
      EXPECT_EQ(r.color.at(x, y, 1), 120);
      EXPECT_EQ(r.color.at(x, y, 2), 250);
    }
  EXPECT_EQ(hit, 24 * 24);  // columns 20..43 and rows 12..35 strictly inside
}

TEST(RenderMesh, NearerSurfaceHidesFartherOneInEitherOrder) {
  Mesh far = Square(1.0f, 3.0f, {0, 0, 255});
  const Mesh near = Square(0.2f, 1.5f, {255, 0, 0});
  Mesh both_orders[2] = {far, near};
  for (int order = 0; order < 2; ++order) {
    Mesh m = both_orders[order];
    const Mesh& other = both_orders[1 - order];
    const auto base = static_cast<uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), other.vertices.begin(), other.vertices.end());
    m.colors.insert(m.colors.end(), other.colors.begin(), other.colors.end());
    for (auto f : other.faces) m.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
    MeshRenderOptions o;
    o.ambient = 1.0;
    const MeshRender r = RenderMesh(m, kCamera, Rigid3d::Identity(), o);
    // Centre pixel: the near square; a pixel only the far square covers.
    EXPECT_EQ(r.color.at(32, 24, 0), 255) << order;
    EXPECT_EQ(r.color.at(32, 24, 2), 0) << order;
    EXPECT_NEAR(r.depth.at(32, 24), 1.5, 1e-6);
    EXPECT_EQ(r.color.at(32 + 12, 24, 2), 255) << order;
    EXPECT_NEAR(r.depth.at(32 + 12, 24), 3.0, 1e-6);
  }
}

TEST(RenderMesh, ColorsAreInterpolatedPerspectiveCorrectly) {
  // A floor-like strip receding from z = 1 to z = 5: black at the near edge, white at the far one.
  Mesh m;
  const std::array<uint8_t, 3> k{0, 0, 0}, w{255, 255, 255};
  AddQuad(&m, {-1, 0.5f, 1}, {1, 0.5f, 1}, {1, 0.5f, 5}, {-1, 0.5f, 5}, {k, k, w, w});
  MeshRenderOptions o;
  o.ambient = 1.0;
  const MeshRender r = RenderMesh(m, Camera::Pinhole(101, 101, 50, 50, 50, 50), Rigid3d::Identity(), o);
  // The 3D midpoint (z = 3, grey 127.5) projects to row 50 + 50 * 0.5 / 3; screen-space
  // interpolation would give the grey of the row half way between the edges' rows (z = 5/3).
  for (const double z : {1.5, 3.0, 4.0}) {
    const int y = static_cast<int>(std::lround(50 + 50 * 0.5 / z));
    const double z_row = 0.5 * 50 / (y - 50.0);  // depth seen at that row's centre
    const double expected = 255.0 * (z_row - 1) / 4;
    EXPECT_NEAR(r.color.at(50, y, 0), expected, 1.01) << "row " << y;
    EXPECT_NEAR(r.depth.at(50, y), z_row, 1e-5);
  }
}

TEST(RenderMesh, HeadLightShadeAndDefaultColor) {
  // A triangle tilted by 60 degrees about the y axis with its centroid straight ahead:
  // shade = ambient + (1 - ambient) * cos 60.
  Mesh m;
  const Eigen::Matrix3f R = Eigen::AngleAxisf(static_cast<float>(M_PI / 3), Vector3f::UnitY()).toRotationMatrix();
  for (const Vector3f& v : {Vector3f(0, 0.6f, 0), Vector3f(-0.52f, -0.3f, 0), Vector3f(0.52f, -0.3f, 0)})
    m.vertices.push_back(R * v + Vector3f(0, 0, 2));
  m.faces.push_back({0, 1, 2});  // no colors: default_color
  MeshRenderOptions o;
  o.default_color = {200, 100, 40};
  o.background = {1, 2, 3};
  const MeshRender r = RenderMesh(m, kCamera, Rigid3d::Identity(), o);
  const double shade = 0.25 + 0.75 * 0.5;
  EXPECT_NEAR(r.color.at(32, 24, 0), 200 * shade, 1.0);
  EXPECT_NEAR(r.color.at(32, 24, 1), 100 * shade, 1.0);
  EXPECT_NEAR(r.color.at(32, 24, 2), 40 * shade, 1.0);
  EXPECT_EQ(r.color.at(0, 0, 0), 1);
  EXPECT_EQ(r.color.at(0, 0, 1), 2);
  EXPECT_EQ(r.color.at(0, 0, 2), 3);
}

TEST(RenderMesh, SceneMeshMatchesRendererDepth) {
  // The same scene through Renderer (double vertices, exact ray-plane depth) and through
  // RenderMesh (its float Mesh): the same pixels are covered and depths agree to float rounding.
  SynthOptions so;
  so.out_dir = "unused";
  so.frames = 20;
  so.width = 160;
  so.height = 120;
  auto setup = PrepareSynth(so);
  ASSERT_TRUE(setup.ok()) << setup.status().ToString();
  const Mesh mesh = SceneToMesh(setup->scene);
  const Renderer renderer(setup->scene);
  for (const size_t i : {size_t{0}, size_t{10}, size_t{19}}) {
    const Rigid3d pose = setup->WorldFromCam(setup->frame_stamps_ns[i]);
    const RenderedFrame a = renderer.Render(RenderCamera(setup->camera), pose);
    const MeshRender b = RenderMesh(mesh, setup->camera, pose);
    int differ = 0, compared = 0;
    for (int y = 0; y < so.height; ++y)
      for (int x = 0; x < so.width; ++x) {
        const float da = a.depth.at(x, y), db = b.depth.at(x, y);
        if ((da > 0) != (db > 0)) {
          ++differ;
          continue;
        }
        if (da <= 0) continue;
        ++compared;
        if (std::abs(da - db) > 1e-4f * da) ++differ;  // a silhouette pixel won by another face
      }
    EXPECT_GT(compared, so.width * so.height / 2);
    EXPECT_LE(differ, so.width * so.height / 200) << "frame " << i;
  }
}

TEST(RenderMesh, DistortedCameraIsAProgrammerError) {
  Camera cam = kCamera;
  cam.model = CameraModel::kRadTan;
  cam.distortion = {0.1, 0, 0, 0};
  EXPECT_THROW(RenderMesh(Square(0.5f, 2.0f, {1, 2, 3}), cam, Rigid3d::Identity()), CheckError);
}

}  // namespace
}  // namespace semslam::synth
