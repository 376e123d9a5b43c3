// FuseDepthMaps on exact depth maps of the small terrain survey: the fused points lie on the
// generator's scene mesh, their normals are the surface's, and the min_num_pixels rule holds.
#include "semslam/mvs/fusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mvs_test_scene.h"
#include "semslam/synth/renderer.h"

namespace semslam::mvs {
namespace {

struct FusionTestFrames {
  std::vector<FusionView> views;
  std::vector<Image<uint32_t>> faces;  // visible face per pixel, per view
};

Eigen::Vector3d FusionTestFaceNormal(const synth::Scene& s, uint32_t f) {
  const auto& t = s.faces[f];
  return (s.vertices[t[1]] - s.vertices[t[0]]).cross(s.vertices[t[2]] - s.vertices[t[0]]).normalized();
}

// Exact depth, face normals (camera frame) and colour of every `step`-th frame (`count` views).
FusionTestFrames FusionTestRender(size_t step, size_t count) {
  const mvs_test::TerrainViews& tv = mvs_test::SmallTerrainSurvey();
  const synth::Renderer renderer(tv.setup.scene);
  const synth::RenderCamera cam(tv.setup.camera);
  FusionTestFrames out;
  for (size_t k = 0; k < count; ++k) {
    const Rigid3d pose = tv.images[k * step].world_from_cam;
    synth::RenderedFrame f = renderer.Render(cam, pose);
    FusionView v;
    v.camera = tv.setup.camera;
    v.world_from_cam = pose;
    v.normal = Image<float>(v.camera.width, v.camera.height, 3, 0.0f);
    for (size_t i = 0; i < f.faces.num_pixels(); ++i) {
      if (f.faces.data()[i] == synth::kNoFace) continue;
      Eigen::Vector3d n = pose.rotation.conjugate() * FusionTestFaceNormal(tv.setup.scene, f.faces.data()[i]);
      if (n.z() > 0) n = -n;  // towards the camera
      for (int c = 0; c < 3; ++c) v.normal.data()[i * 3 + c] = static_cast<float>(n[c]);
    }
    v.depth = std::move(f.depth);
    v.color = std::move(f.color);
    out.views.push_back(std::move(v));
    out.faces.push_back(std::move(f.faces));
  }
  return out;
}

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Eigen::Vector3d FusionTestClosest(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Distance of p to the scene faces seen within 3 pixels of p's projection into the first view that sees it.
double FusionTestDistanceToMesh(const FusionTestFrames& fr, const synth::Scene& scene, const Eigen::Vector3d& p) {
  for (size_t k = 0; k < fr.views.size(); ++k) {
    const FusionView& v = fr.views[k];
    const auto uv = v.camera.Project(v.world_from_cam.Inverse() * p);
    if (!uv) continue;
    const int u = static_cast<int>(std::lround(uv->x())), r = static_cast<int>(std::lround(uv->y()));
    if (u < 3 || r < 3 || u >= v.camera.width - 3 || r >= v.camera.height - 3) continue;
    double best = 1e30;
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx) {
        const uint32_t f = fr.faces[k].row(r + dy)[u + dx];
        if (f == synth::kNoFace) continue;
        const auto& t = scene.faces[f];
        best = std::min(best, (p - FusionTestClosest(p, scene.vertices[t[0]], scene.vertices[t[1]],
                                                    scene.vertices[t[2]])).norm());
      }
    return best;
  }
  return -1;  // seen by no view away from its border
}

TEST(Fusion, ExactDepthMapsFuseOntoTheSceneMeshWithItsNormals) {
  const mvs_test::TerrainViews& tv = mvs_test::SmallTerrainSurvey();
  FusionTestFrames fr = FusionTestRender(3, 5);  // 18 m apart at 60 m: each view overlaps the next ones
  SetSequenceNeighbours(&fr.views, 3);
  FusionOptions o;
  auto cloud = FuseDepthMaps(fr.views, o);
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  ASSERT_TRUE(cloud->Validate().ok());
  ASSERT_EQ(cloud->normals.size(), cloud->vertices.size());
  ASSERT_EQ(cloud->colors.size(), cloud->vertices.size());
  size_t valid = 0;
  for (const FusionView& v : fr.views)
    for (size_t i = 0; i < v.depth.num_pixels(); ++i) valid += v.depth.data()[i] > 0;
  // Each point takes at least min_num_pixels pixels, each pixel at most one point.
  EXPECT_LE(cloud->num_vertices() * static_cast<size_t>(o.min_num_pixels), valid);
  // The points are means of exact surface points within max_reprojection_px (2 px = 2 * 60 m / f,
  // about 0.9 m here) of the reference: the mean of points on one facet lies on it (up to float
  // rounding), the mean of points on folded facets lies off the mesh by at most the patch radius
  // times the sine of the fold, a few degrees on this terrain: the bound is 3 % of the patch radius
  // (0.027 m, 0.05 % of the depth; measured: median 5e-7 m, 99th percentile 0.005 m, max 0.020 m).
  const double patch_m = o.max_reprojection_px * 60.0 / tv.setup.camera.fx;
  size_t checked = 0, far = 0, bad_normal = 0;
  std::vector<double> dists;
  for (size_t i = 0; i < cloud->num_vertices(); ++i) {
    const Eigen::Vector3d p = cloud->vertices[i].cast<double>();
    const double d = FusionTestDistanceToMesh(fr, tv.setup.scene, p);
    if (d < 0) continue;
    ++checked;
    dists.push_back(d);
    far += d > 0.03 * patch_m;
    bad_normal += std::abs(cloud->normals[i].z()) < std::cos(25.0 * M_PI / 180.0);  // terrain: no steeper slopes
  }
  EXPECT_GT(checked, cloud->num_vertices() * 9 / 10);
  ASSERT_FALSE(dists.empty());
  std::sort(dists.begin(), dists.end());
  EXPECT_EQ(far, 0u) << "of " << checked << ", max " << dists.back() << " m";
  EXPECT_LT(dists[dists.size() / 2], 1e-4);
  EXPECT_EQ(bad_normal, 0u);
  // Most surface seen twice is fused: about one point per min_num_pixels..views pixels.
  EXPECT_GT(cloud->num_vertices(), valid / 10);
}

TEST(Fusion, MinNumPixelsDropsSurfaceSeenByTooFewViews) {
  FusionTestFrames fr = FusionTestRender(3, 1);
  SetSequenceNeighbours(&fr.views, 3);
  size_t valid = 0;
  for (size_t i = 0; i < fr.views[0].depth.num_pixels(); ++i) valid += fr.views[0].depth.data()[i] > 0;
  FusionOptions o;
  o.min_num_pixels = 1;  // one view: every pixel is its own point
  auto one = FuseDepthMaps(fr.views, o);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->num_vertices(), valid);
  o.min_num_pixels = 2;
  auto none = FuseDepthMaps(fr.views, o);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->num_vertices(), 0u);
  // A depth map that disagrees (10 % farther) with the other view fuses nothing with it.
  FusionTestFrames two = FusionTestRender(1, 2);
  for (size_t i = 0; i < two.views[1].depth.num_pixels(); ++i) two.views[1].depth.data()[i] *= 1.1f;
  SetSequenceNeighbours(&two.views, 1);
  auto apart = FuseDepthMaps(two.views, o);
  ASSERT_TRUE(apart.ok());
  EXPECT_EQ(apart->num_vertices(), 0u);
  o.min_num_pixels = 0;
  EXPECT_FALSE(FuseDepthMaps(two.views, o).ok());
}

}  // namespace
}  // namespace semslam::mvs
