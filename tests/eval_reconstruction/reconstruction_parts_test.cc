// Sampling, distances and metric formulas of the reconstruction evaluation, against analytic
// values and brute-force oracles.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "mesh_fixtures.h"
#include "semslam/eval/reconstruction_align.h"
#include "semslam/eval/reconstruction_distance.h"
#include "semslam/eval/reconstruction_metrics.h"
#include "semslam/eval/reconstruction_sampling.h"

namespace semslam::eval {
namespace {

using semslam::testing::BruteForceCloudDistance;
using semslam::testing::BruteForceMeshDistance;
using semslam::testing::MakeGrid;
using semslam::testing::MakePlane;
using semslam::testing::MakeUvSphere;

TEST(SampleMeshSurface, CountFollowsAreaAndPointsLieOnTheSurface) {
  Mesh m = MakePlane(10, 2.0, 0.5);  // 4 m^2
  SurfaceSamplingOptions o;
  o.density_per_m2 = 2500;
  std::vector<uint32_t> face;
  auto s = SampleMeshSurface(m, o, &face);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  // Per-triangle counts are floor(e + u): the total is within the number of faces of 10000 and,
  // being a sum of 200 independent [-1,1) errors, in practice within a few tens.
  EXPECT_NEAR(static_cast<double>(s->vertices.size()), 10000.0, 60.0);
  ASSERT_EQ(face.size(), s->vertices.size());
  ASSERT_EQ(s->normals.size(), s->vertices.size());
  for (size_t i = 0; i < s->vertices.size(); ++i) {
    const auto& p = s->vertices[i];
    EXPECT_FLOAT_EQ(p.z(), 0.5f);
    EXPECT_GE(p.x(), 0.f);
    EXPECT_LE(p.x(), 2.f);
    EXPECT_GE(p.y(), 0.f);
    EXPECT_LE(p.y(), 2.f);
    EXPECT_NEAR(std::abs(s->normals[i].z()), 1.f, 1e-6f);
    // On its own triangle.
    Mesh tri;
    tri.vertices = m.vertices;
    tri.faces = {m.faces[face[i]]};
    EXPECT_LT(BruteForceMeshDistance(tri, p), 1e-6);
  }
}

TEST(SampleMeshSurface, UniformByAreaAcrossTriangles) {
  // Two triangles, areas 0.5 and 4.5 m^2: samples split 1:9, mean position in each quadrant
  // region proportional to area.
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {8, 0, 0}, {5, 3, 0}};
  m.faces = {{0, 1, 2}, {3, 4, 5}};
  SurfaceSamplingOptions o;
  o.density_per_m2 = 2000;
  std::vector<uint32_t> face;
  auto s = SampleMeshSurface(m, o, &face);
  ASSERT_TRUE(s.ok());
  size_t n0 = 0, n1 = 0;
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < face.size(); ++i) {
    if (face[i] == 0) {
      ++n0;
      c0 += s->vertices[i].cast<double>();
    } else {
      ++n1;
    }
  }
  EXPECT_NEAR(static_cast<double>(n0), 1000.0, 1.0);
  EXPECT_NEAR(static_cast<double>(n1), 9000.0, 1.0);
  // Uniform inside the triangle: the sample mean is the centroid (1/3, 1/3).
  c0 /= static_cast<double>(n0);
  EXPECT_NEAR(c0.x(), 1.0 / 3.0, 0.01);
  EXPECT_NEAR(c0.y(), 1.0 / 3.0, 0.01);
  // Second moment of a uniform right triangle with legs 1: E[x^2] = 1/6.
  double ex2 = 0;
  for (size_t i = 0; i < face.size(); ++i)
    if (face[i] == 0) ex2 += s->vertices[i].x() * s->vertices[i].x();
  EXPECT_NEAR(ex2 / static_cast<double>(n0), 1.0 / 6.0, 0.01);
}

TEST(SampleMeshSurface, DeterministicForASeedAndCarriesLabels) {
  Mesh m = MakeUvSphere(1.0, 8, 16);
  m.face_labels.assign(m.faces.size(), 7);
  m.face_labels[0] = 3;
  SurfaceSamplingOptions o;
  o.density_per_m2 = 500;
  auto a = SampleMeshSurface(m, o), b = SampleMeshSurface(m, o);
  o.seed = 99;
  auto c = SampleMeshSurface(m, o);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->vertices, b->vertices);
  EXPECT_NE(a->vertices, c->vertices);
  ASSERT_EQ(a->labels.size(), a->vertices.size());
  for (uint16_t l : a->labels) EXPECT_TRUE(l == 7 || l == 3);
}

TEST(SampleMeshSurface, RejectsCloudsAndBadDensity) {
  Mesh cloud;
  cloud.vertices = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_FALSE(SampleMeshSurface(cloud, {}).ok());
  SurfaceSamplingOptions o;
  o.density_per_m2 = -1;
  EXPECT_FALSE(SampleMeshSurface(MakePlane(1, 1, 0), o).ok());
  o.density_per_m2 = 1e9;
  o.max_samples = 1000;
  EXPECT_FALSE(SampleMeshSurface(MakePlane(1, 1, 0), o).ok());
}

TEST(VoxelDownsample, CentroidAndMajorityPerVoxel) {
  PointCloud c;
  c.vertices = {{0.01f, 0.01f, 0.01f}, {0.03f, 0.05f, 0.07f}, {0.02f, 0.03f, 0.04f}, {0.15f, 0.01f, 0.01f}};
  c.labels = {4, 2, 4, 9};
  const PointCloud d = VoxelDownsample(c, 0.1).value();
  ASSERT_EQ(d.vertices.size(), 2u);
  ASSERT_EQ(d.labels.size(), 2u);
  // Order follows the voxel key: voxel (0,0,0) before (1,0,0).
  EXPECT_NEAR(d.vertices[0].x(), 0.02f, 1e-6f);
  EXPECT_NEAR(d.vertices[0].y(), 0.03f, 1e-6f);
  EXPECT_NEAR(d.vertices[0].z(), 0.04f, 1e-6f);
  EXPECT_EQ(d.labels[0], 4);
  EXPECT_EQ(d.labels[1], 9);
  EXPECT_EQ(VoxelDownsample(c, 0)->vertices.size(), 4u);
  // Negative coordinates land in their own voxels (floor, not truncation).
  PointCloud n;
  n.vertices = {{-0.01f, 0, 0}, {0.01f, 0, 0}};
  EXPECT_EQ(VoxelDownsample(n, 0.1)->vertices.size(), 2u);
}

TEST(VoxelDownsample, GridIndicesBeyondTheKeyRangeAreErrors) {
  PointCloud c;
  c.vertices = {{0.5f, 0.5f, 0.5f}, {21000.f, 0.f, 0.f}};
  // Points 21 km apart at 1 cm would alias (the key keeps 21 bits per axis).
  auto r = VoxelDownsample(c, 0.01);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("21000"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("21-bit key range"), std::string::npos) << r.status().message();
  EXPECT_FALSE(VoxelDownsample(c, 1e-9).ok());
  EXPECT_TRUE(VoxelDownsample(c, 0.1).ok());
  c.vertices[1] = Eigen::Vector3f(std::nanf(""), 0.f, 0.f);
  EXPECT_FALSE(VoxelDownsample(c, 0.1).ok());
}

TEST(VoxelMask, GridIndicesBeyondTheKeyRangeAreErrors) {
  VoxelMask mask(1e-9);
  const Status st = mask.AddPoints({{0.5f, 0.5f, 0.5f}});
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("21-bit key range"), std::string::npos) << st.message();
  EXPECT_FALSE(mask.status().ok());  // remembered for EvaluateReconstruction's option check
  EXPECT_EQ(mask.size(), 0u);
  // Non-finite points mark nothing; far points are outside the mask, never aliased into it.
  VoxelMask ok(0.1);
  ASSERT_TRUE(ok.AddPoints({{0.05f, 0.05f, 0.05f}, {std::nanf(""), 0.f, 0.f}}).ok());
  EXPECT_EQ(ok.size(), 1u);
  EXPECT_TRUE(ok.Contains({0.05f, 0.05f, 0.05f}));
  EXPECT_FALSE(ok.Contains({0.05f + 0.1f * 2097152.f, 0.05f, 0.05f}));
  EXPECT_FALSE(ok.AddPoints({{0.f, 0.f, 0.f}}, VoxelMask::kMaxDilation + 1).ok());
}

TEST(SampleMeshSurface, CountIsBoundedBeforeAllocating) {
  Mesh m = MakePlane(2, 1.0, 0.0);
  for (auto& v : m.vertices) v *= 3e38f;
  auto r = SampleMeshSurface(m, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("--density_per_m2"), std::string::npos) << r.status().message();
  SurfaceSamplingOptions o;
  o.max_samples = kMaxSurfaceSamples + 1;
  EXPECT_FALSE(o.Check().ok());
  Mesh nan = MakePlane(2, 1.0, 0.0);
  nan.vertices[0].x() = std::nanf("");
  EXPECT_FALSE(SampleMeshSurface(nan, {}).ok());
}

TEST(SurfaceDistance, MeshMatchesBruteForce) {
  Mesh m = MakeGrid(
      6, 5, -1, -1, 2, 2, [](double x, double y) { return 0.3 * std::sin(2 * x) * std::cos(3 * y); }, 7);
  auto d = SurfaceDistance::Build(m, SurfaceKind::kMesh);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  std::vector<Eigen::Vector3f> q;
  for (int i = 0; i < 500; ++i) q.emplace_back(u(rng), u(rng), u(rng));
  const DistanceQuery r = (*d)->Query(q, true);
  for (size_t i = 0; i < q.size(); ++i) {
    EXPECT_NEAR(r.distances[i], BruteForceMeshDistance(m, q[i]), 1e-5);
    EXPECT_NEAR((r.closest[i] - q[i]).norm(), r.distances[i], 1e-5);
    ASSERT_LT(r.nearest[i], m.faces.size());
  }
}

TEST(SurfaceDistance, CloudMatchesBruteForceAndEstimatesNormals) {
  Mesh plane = MakePlane(30, 1.0, 0.25);  // a flat cloud: normals along z
  auto d = SurfaceDistance::Build(plane, SurfaceKind::kCloud, /*with_normals=*/true);
  ASSERT_TRUE(d.ok());
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.2f, 1.2f);
  std::vector<Eigen::Vector3f> q;
  for (int i = 0; i < 300; ++i) q.emplace_back(u(rng), u(rng), u(rng));
  const DistanceQuery r = (*d)->Query(q);
  for (size_t i = 0; i < q.size(); ++i) {
    EXPECT_NEAR(r.distances[i], BruteForceCloudDistance(plane.vertices, q[i]), 1e-6);
    EXPECT_NEAR(std::abs((*d)->Normal(r.nearest[i]).z()), 1.f, 1e-4f);
  }
}

TEST(SurfaceDistance, MeshModeNeedsFaces) {
  Mesh cloud;
  cloud.vertices = {{0, 0, 0}};
  const auto d = SurfaceDistance::Build(cloud, SurfaceKind::kMesh);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("no faces"), std::string::npos);
  EXPECT_FALSE(SurfaceDistance::Build(Mesh(), SurfaceKind::kCloud).ok());
}

TEST(DistanceMetrics, SummaryOfKnownValues) {
  const std::vector<float> d = {0.01f, 0.03f, 0.02f, 0.10f};
  const DistanceStats s = SummarizeDistances(d, {0.02, 0.05});
  EXPECT_EQ(s.count, 4u);
  EXPECT_NEAR(s.mean, 0.04, 1e-7);
  EXPECT_NEAR(s.median, 0.025, 1e-7);
  EXPECT_NEAR(s.rmse, std::sqrt((1e-4 + 9e-4 + 4e-4 + 1e-2) / 4), 1e-7);
  EXPECT_NEAR(s.max, 0.10, 1e-7);
  EXPECT_DOUBLE_EQ(s.fraction_within[0], 0.5);
  EXPECT_DOUBLE_EQ(s.fraction_within[1], 0.75);
  EXPECT_NEAR(SummarizeDistances({0.5f, 0.1f, 0.3f}, {}).median, 0.3, 1e-7);
  EXPECT_NEAR(MeanBelow(d, 0.05), 0.02, 1e-7);
  const PrecisionRecall pr = ComputePrecisionRecall(d, {0.01f, 0.2f}, 0.05);
  EXPECT_DOUBLE_EQ(pr.precision, 0.75);
  EXPECT_DOUBLE_EQ(pr.recall, 0.5);
  EXPECT_NEAR(pr.fscore, 2 * 0.75 * 0.5 / 1.25, 1e-12);
  EXPECT_EQ(SummarizeDistances({}, {0.1}).count, 0u);
}

TEST(SemanticMetrics, HandCountedConfusion) {
  // GT:   1 1 1 2 2 0(ignored) 3
  // pred: 1 2 1 2 - 1          3
  const std::vector<uint16_t> gt = {1, 1, 1, 2, 2, 0, 3};
  const std::vector<int32_t> pred = {1, 2, 1, 2, kNoPrediction, 1, 3};
  const SemanticMetrics m = ComputeSemanticMetrics(gt, pred, 0);
  ASSERT_EQ(m.classes, (std::vector<uint16_t>{1, 2, 3}));
  EXPECT_EQ(m.evaluated, 6);
  EXPECT_EQ(m.unpredicted, 1);
  EXPECT_EQ(m.confusion[0], (std::vector<int64_t>{2, 1, 0, 0}));
  EXPECT_EQ(m.confusion[1], (std::vector<int64_t>{0, 1, 0, 1}));
  EXPECT_EQ(m.confusion[2], (std::vector<int64_t>{0, 0, 1, 0}));
  // Reconstructed-only scoring: class 1 IoU 2/3, class 2: TP 1, FP 1, FN 0 -> 1/2, class 3: 1.
  EXPECT_NEAR(m.per_class[0].iou, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(m.per_class[1].iou, 0.5, 1e-12);
  EXPECT_NEAR(m.per_class[2].iou, 1.0, 1e-12);
  EXPECT_NEAR(m.miou, (2.0 / 3.0 + 0.5 + 1.0) / 3.0, 1e-12);
  EXPECT_NEAR(m.overall_accuracy, 4.0 / 5.0, 1e-12);
  EXPECT_NEAR(m.mean_class_accuracy, (2.0 / 3.0 + 1.0 + 1.0) / 3.0, 1e-12);
  // Unpredicted as errors: class 2 gets FN 1 -> IoU 1/3, accuracy 1/2.
  const SemanticMetrics e = ComputeSemanticMetrics(gt, pred, 0, true);
  EXPECT_NEAR(e.per_class[1].iou, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(e.per_class[1].accuracy, 0.5, 1e-12);
  EXPECT_NEAR(e.overall_accuracy, 4.0 / 6.0, 1e-12);
}

TEST(VoxelMask, DepthImageMarksTheObservedSurface) {
  // A fronto-parallel wall 2 m in front of a camera that sits at x = 1 in the world.
  const Camera cam = Camera::Pinhole(64, 48, 50, 50, 31.5, 23.5);
  DepthImage depth(64, 48, 1, 2.0f);
  depth.at(0, 0) = 0.f;  // invalid pixel
  VoxelMask mask(0.1);
  ASSERT_TRUE(mask.AddDepthImage(cam, depth, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0)), 2).ok());
  EXPECT_TRUE(mask.Contains(Eigen::Vector3f(1.f, 0.f, 2.05f)));
  EXPECT_FALSE(mask.Contains(Eigen::Vector3f(1.f, 0.f, 1.5f)));     // free space in front of the wall
  EXPECT_FALSE(mask.Contains(Eigen::Vector3f(-0.5f, 0.f, 2.05f)));  // outside the view (half width 1.26 m at 2 m)
  VoxelMask far(0.1);
  ASSERT_TRUE(far.AddDepthImage(cam, depth, Rigid3d::Identity(), 2, 0, /*max_depth_m=*/1.5).ok());
  EXPECT_EQ(far.size(), 0u);
}

TEST(LabelMapping, ParsesAndReportsBadLines) {
  auto m = ParseLabelMapping("src_id,dst_id\n# VOC -> indoor\n15, 14\n9,5\n\n", "map.csv");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  size_t unmapped = 0;
  EXPECT_EQ(m->Apply({15, 9, 3}, 0, &unmapped), (std::vector<uint16_t>{14, 5, 0}));
  EXPECT_EQ(unmapped, 1u);
  const auto bad = ParseLabelMapping("1,2\n3,x\n", "map.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("map.csv:2"), std::string::npos) << bad.status().message();
  EXPECT_FALSE(ParseLabelMapping("1,2\n1,3\n", "dup.csv").ok());
  EXPECT_FALSE(ParseLabelMapping("# nothing\n", "empty.csv").ok());
}

}  // namespace
}  // namespace semslam::eval
