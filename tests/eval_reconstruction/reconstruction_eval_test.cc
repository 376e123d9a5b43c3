// End-to-end analytic cases of EvaluateReconstruction (in memory).
#include <cmath>

#include <gtest/gtest.h>

#include "mesh_fixtures.h"
#include "semslam/eval/reconstruction_eval.h"

namespace semslam::eval {
namespace {

using semslam::testing::KeepFaces;
using semslam::testing::MakeGrid;
using semslam::testing::MakePlane;
using semslam::testing::MakeUvSphere;

ReconstructionEvalOptions Options(double density = 20000) {
  ReconstructionEvalOptions o;
  o.sampling.density_per_m2 = density;
  return o;
}

TEST(EvaluateReconstruction, PlaneShiftedByDGivesAccuracyAndCompletenessD) {
  const double d = 0.03;
  const Mesh gt = MakePlane(4, 1.0, 0.0);
  const Mesh rec = MakePlane(7, 1.0, d);
  auto r = EvaluateReconstruction(rec, gt, Options());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->rec_mode, "mesh");
  EXPECT_NEAR(r->accuracy.mean, d, 1e-6);
  EXPECT_NEAR(r->accuracy.median, d, 1e-6);
  EXPECT_NEAR(r->accuracy.rmse, d, 1e-6);
  EXPECT_NEAR(r->completeness.mean, d, 1e-6);
  EXPECT_NEAR(r->completeness.median, d, 1e-6);
  // Thresholds 1, 2, 5, 10 cm: nothing within 1 and 2 cm, everything within 5 and 10.
  ASSERT_EQ(r->accuracy.fraction_within.size(), 4u);
  EXPECT_EQ(r->accuracy.fraction_within[1], 0.0);
  EXPECT_EQ(r->accuracy.fraction_within[2], 1.0);
  EXPECT_EQ(r->completeness.fraction_within[1], 0.0);
  EXPECT_EQ(r->completeness.fraction_within[3], 1.0);
  EXPECT_EQ(r->tanks_and_temples.fscore, 1.0);  // tau 5 cm > d
  EXPECT_NEAR(r->dtu.accuracy, 0.0, 1e-12);     // every distance is above DTU's 2 cm cap
  // The same with the reconstruction as a dense cloud: accuracy is still exactly d.
  Mesh cloud = MakePlane(100, 1.0, d);
  cloud.faces.clear();
  ReconstructionEvalOptions o = Options();
  o.voxel_size_m = 0;  // keep the 1 cm grid as it is
  auto c = EvaluateReconstruction(cloud, gt, o);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->rec_mode, "cloud");
  EXPECT_NEAR(c->accuracy.mean, d, 1e-6);
  EXPECT_NEAR(c->accuracy.median, d, 1e-6);
  // Completeness to a 1 cm grid of points: at least d, at most sqrt(d^2 + half-diagonal^2).
  EXPECT_GE(c->completeness.mean, d - 1e-6);
  EXPECT_LE(c->completeness.max, std::sqrt(d * d + 2 * 0.005 * 0.005) + 1e-5);
}

TEST(EvaluateReconstruction, HalfCoveredSphereHasCompletenessOneHalf) {
  const double radius = 1.0;
  const Mesh gt = MakeUvSphere(radius, 32, 64);
  const Mesh rec = KeepFaces(gt, [](const Eigen::Vector3f& c) { return c.z() > 0; });
  ReconstructionEvalOptions o = Options(5000);
  const double t = 0.002;
  o.thresholds_m = {t, 0.5};
  auto r = EvaluateReconstruction(rec, gt, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // Upper half covered exactly; of the lower half only a band of geodesic width ~t at the
  // equator is within t: area share t / (2 r).
  EXPECT_NEAR(r->completeness.fraction_within[0], 0.5 + t / (2 * radius), 2e-3);
  EXPECT_LT(r->accuracy.max, 1e-5);  // the reconstruction lies on the GT
  EXPECT_NEAR(r->tanks_and_temples.precision, 1.0, 1e-12);
}

Mesh LabelledScene() {
  // A floor (label 1) and two walls (labels 2, 3) as separate grids, with face labels.
  Mesh floor = MakePlane(10, 2.0, 0.0);
  floor.face_labels.assign(floor.faces.size(), 1);
  Mesh m = floor;
  const auto add = [&](const Mesh& part, uint16_t label) {
    const uint32_t base = static_cast<uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), part.vertices.begin(), part.vertices.end());
    for (auto f : part.faces) {
      m.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
      m.face_labels.push_back(label);
    }
  };
  Mesh wall_x = MakeGrid(10, 5, 0, 0, 2, 1, [](double, double) { return 0.0; });
  for (auto& v : wall_x.vertices) v = Eigen::Vector3f(v.x(), 0.f, v.y());  // plane y = 0
  add(wall_x, 2);
  Mesh wall_y = MakeGrid(10, 5, 0, 0, 2, 1, [](double, double) { return 0.0; });
  for (auto& v : wall_y.vertices) v = Eigen::Vector3f(0.f, v.x(), v.y());  // plane x = 0
  add(wall_y, 3);
  return m;
}

TEST(EvaluateReconstruction, PerfectLabelsGiveMiouOneAndASwapTheExpectedConfusion) {
  const Mesh gt = LabelledScene();
  auto r = EvaluateReconstruction(gt, gt, Options(2000));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE(r->semantic.has_value());
  EXPECT_DOUBLE_EQ(r->semantic->metrics.miou, 1.0);
  EXPECT_DOUBLE_EQ(r->semantic->metrics.overall_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(r->semantic->metrics.mean_class_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(r->semantic->completeness_of_semantics, 1.0);

  // Swap walls 2 <-> 3 in the reconstruction: every wall sample lands off the diagonal.
  Mesh swapped = gt;
  for (auto& l : swapped.face_labels) l = l == 2 ? 3 : (l == 3 ? 2 : l);
  ReconstructionEvalSamples samples;
  auto s = EvaluateReconstruction(swapped, gt, Options(2000), &samples);
  ASSERT_TRUE(s.ok());
  const SemanticMetrics& m = s->semantic->metrics;
  ASSERT_EQ(m.classes, (std::vector<uint16_t>{1, 2, 3}));
  int64_t n1 = 0, n2 = 0, n3 = 0;
  for (uint16_t l : samples.gt.labels) (l == 1 ? n1 : l == 2 ? n2 : n3)++;
  ASSERT_GT(n2, 0);
  EXPECT_EQ(m.confusion[0], (std::vector<int64_t>{n1, 0, 0, 0}));
  EXPECT_EQ(m.confusion[1], (std::vector<int64_t>{0, 0, n2, 0}));
  EXPECT_EQ(m.confusion[2], (std::vector<int64_t>{0, n3, 0, 0}));
  EXPECT_NEAR(m.miou, 1.0 / 3.0, 1e-12);  // floor IoU 1, walls 0
  EXPECT_NEAR(m.overall_accuracy, static_cast<double>(n1) / (n1 + n2 + n3), 1e-12);

  // A mapping file fixes the swap again.
  ReconstructionEvalOptions o = Options(2000);
  o.rec_label_map = LabelMapping{{{1, 1}, {2, 3}, {3, 2}}};
  auto fixed = EvaluateReconstruction(swapped, gt, o);
  ASSERT_TRUE(fixed.ok());
  EXPECT_DOUBLE_EQ(fixed->semantic->metrics.miou, 1.0);
}

TEST(EvaluateReconstruction, CompletenessOfSemanticsCountsMissingSurface) {
  const Mesh gt = LabelledScene();
  // Reconstruct only the floor, correctly labelled: floor share of GT area is 4 / (4 + 2 + 2).
  const Mesh rec = KeepFaces(gt, [](const Eigen::Vector3f& c) { return c.z() < 1e-4f; });
  ReconstructionEvalOptions o = Options(4000);
  o.label_max_dist_m = 0.01;
  auto r = EvaluateReconstruction(rec, gt, o);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->semantic->completeness_of_semantics, 0.5, 0.01);
  // What was reconstructed is right, except the 1 cm bands of wall (2 x 2 m x 0.01 m) that take
  // the floor's label: 4 / 4.04 of the labelled samples are correct.
  EXPECT_NEAR(r->semantic->metrics.overall_accuracy, 4.0 / 4.04, 2e-3);
}

TEST(EvaluateReconstruction, StableUnderReTessellationOfTheGt) {
  // Reconstruction: a wavy sheet; GT: the flat unit square, as 2 triangles or as a 23 x 17 grid
  // with random diagonals.
  const Mesh rec =
      MakeGrid(60, 60, 0, 0, 1, 1, [](double x, double y) { return 0.02 * std::sin(9 * x) * std::cos(7 * y) + 0.01; });
  const Mesh coarse = MakePlane(1, 1.0, 0.0);
  const Mesh fine = MakeGrid(
      23, 17, 0, 0, 1, 1, [](double, double) { return 0.0; }, 11);
  ReconstructionEvalOptions o = Options(100000);
  auto a = EvaluateReconstruction(rec, coarse, o);
  auto b = EvaluateReconstruction(rec, fine, o);
  ASSERT_TRUE(a.ok() && b.ok());
  const auto near = [](const DistanceStats& x, const DistanceStats& y) {
    EXPECT_NEAR(x.mean, y.mean, 1e-3);
    EXPECT_NEAR(x.median, y.median, 1e-3);
    EXPECT_NEAR(x.rmse, y.rmse, 1e-3);
    for (size_t i = 0; i < x.fraction_within.size(); ++i) EXPECT_NEAR(x.fraction_within[i], y.fraction_within[i], 1e-3);
  };
  near(a->accuracy, b->accuracy);
  near(a->completeness, b->completeness);
  // Not trivially equal: the completeness distances vary over the surface.
  EXPECT_GT(a->completeness.fraction_within[0], 0.1);
  EXPECT_LT(a->completeness.fraction_within[0], 0.9);
  EXPECT_NEAR(a->tanks_and_temples.fscore, b->tanks_and_temples.fscore, 1e-3);
  for (size_t i = 0; i < a->eth3d.size(); ++i) EXPECT_NEAR(a->eth3d[i].f1, b->eth3d[i].f1, 1e-3);
  EXPECT_NEAR(a->dtu.overall, b->dtu.overall, 1e-3);
}

Mesh Corner() {
  // Three orthogonal walls: constrains all six degrees of freedom for ICP.
  Mesh m = MakeGrid(20, 20, 0, 0, 2, 2, [](double, double) { return 0.0; });
  const auto add = [&](Mesh part) {
    const uint32_t base = static_cast<uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), part.vertices.begin(), part.vertices.end());
    for (auto f : part.faces) m.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
  };
  Mesh a = MakeGrid(20, 10, 0, 0, 2, 1.5, [](double, double) { return 0.0; });
  for (auto& v : a.vertices) v = Eigen::Vector3f(v.x(), 0.f, v.y());
  add(a);
  Mesh b = MakeGrid(20, 10, 0, 0, 2, 1.5, [](double, double) { return 0.0; });
  for (auto& v : b.vertices) v = Eigen::Vector3f(0.f, v.x(), v.y());
  add(b);
  // A box on the floor breaks the remaining symmetries.
  Mesh c = MakeGrid(5, 5, 0.8, 0.6, 0.4, 0.3, [](double x, double) { return 0.2 + 0.3 * (x - 0.8); });
  add(c);
  return m;
}

TEST(EvaluateReconstruction, TransformAndIcpBringTheReconstructionBack) {
  const Mesh gt = Corner();
  // rec = gt seen from a frame offset by a small rotation and translation, and scaled by 2.
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.03, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Matrix4d rec_from_gt = Eigen::Matrix4d::Identity();
  rec_from_gt.topLeftCorner<3, 3>() = 2.0 * rot;
  rec_from_gt.topRightCorner<3, 1>() = Eigen::Vector3d(0.05, -0.03, 0.04);
  Mesh rec = gt;
  TransformMesh(rec_from_gt, &rec);

  // The exact inverse (a Sim(3) matrix) gives zero error.
  ReconstructionEvalOptions o = Options(3000);
  o.gt_from_rec = rec_from_gt.inverse();
  auto exact = EvaluateReconstruction(rec, gt, o);
  ASSERT_TRUE(exact.ok()) << exact.status().ToString();
  EXPECT_LT(exact->accuracy.max, 1e-5);

  // Scale only (rotation and translation left to ICP).
  o.gt_from_rec = Eigen::Matrix4d::Identity();
  o.gt_from_rec.topLeftCorner<3, 3>() *= 0.5;
  auto unrefined = EvaluateReconstruction(rec, gt, o);
  ASSERT_TRUE(unrefined.ok());
  EXPECT_GT(unrefined->accuracy.mean, 0.01);
  o.icp_enabled = true;
  o.icp.max_correspondence_distance_m = 0.15;
  auto refined = EvaluateReconstruction(rec, gt, o);
  ASSERT_TRUE(refined.ok()) << refined.status().ToString();
  ASSERT_TRUE(refined->icp.has_value());
  EXPECT_LT(refined->accuracy.mean, 1e-4);
  EXPECT_LT(refined->completeness.mean, 1e-4);
  EXPECT_TRUE((refined->gt_from_rec * rec_from_gt).isApprox(Eigen::Matrix4d::Identity(), 1e-3));
}

TEST(EvaluateReconstruction, CropToGtBoxDropsFarOutliers) {
  const Mesh gt = MakePlane(2, 1.0, 0.0);
  Mesh rec = MakePlane(2, 1.0, 0.0);
  // A far-away blob, 1 m^2 like the real part.
  const Mesh blob = MakeGrid(2, 2, 5, 5, 1, 1, [](double, double) { return 3.0; });
  const uint32_t base = static_cast<uint32_t>(rec.vertices.size());
  rec.vertices.insert(rec.vertices.end(), blob.vertices.begin(), blob.vertices.end());
  for (auto f : blob.faces) rec.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
  ReconstructionEvalOptions o = Options(5000);
  auto all = EvaluateReconstruction(rec, gt, o);
  ASSERT_TRUE(all.ok());
  EXPECT_NEAR(all->tanks_and_temples.precision, 0.5, 0.01);
  o.crop_margin_m = 0.1;
  auto cropped = EvaluateReconstruction(rec, gt, o);
  ASSERT_TRUE(cropped.ok());
  EXPECT_DOUBLE_EQ(cropped->tanks_and_temples.precision, 1.0);
  // An observed-voxel mask over the left half keeps only that half of both sides (mask points at
  // the centres of the 5 cm voxels covering x in [0, 0.5), y in [0, 1), z in [0, 0.05)).
  o.crop_margin_m = -1;
  VoxelMask mask(0.05);
  ASSERT_TRUE(mask.AddPoints(MakeGrid(9, 19, 0.025, 0.025, 0.45, 0.95, [](double, double) { return 0.025; }).vertices).ok());
  o.observed_mask = mask;
  auto masked = EvaluateReconstruction(rec, gt, o);
  ASSERT_TRUE(masked.ok());
  EXPECT_DOUBLE_EQ(masked->tanks_and_temples.precision, 1.0);
  EXPECT_NEAR(static_cast<double>(masked->gt_samples), 0.5 * all->gt_samples, 0.01 * all->gt_samples);
}

TEST(EvaluateReconstruction, BadInputsAreClearErrors) {
  const Mesh gt = MakePlane(2, 1.0, 0.0);
  Mesh cloud = gt;
  cloud.faces.clear();
  ReconstructionEvalOptions o = Options(1000);
  EXPECT_FALSE(EvaluateReconstruction(Mesh(), gt, o).ok());
  EXPECT_FALSE(EvaluateReconstruction(gt, Mesh(), o).ok());
  // GT without faces is fine as a cloud, an error when a mesh metric is asked.
  EXPECT_TRUE(EvaluateReconstruction(gt, cloud, o).ok());
  o.gt_mode = SurfaceMode::kMesh;
  auto e = EvaluateReconstruction(gt, cloud, o);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(ExitCodeFor(e.status()), 2);
  EXPECT_NE(e.status().message().find("no faces"), std::string::npos);
  o.gt_mode = SurfaceMode::kAuto;
  o.semantic = SemanticMode::kOn;
  auto s = EvaluateReconstruction(gt, gt, o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(ExitCodeFor(s.status()), 2);
  EXPECT_NE(s.status().message().find("label"), std::string::npos);
  // Non-finite points in a cloud are dropped, not propagated.
  Mesh nan_cloud = cloud;
  nan_cloud.vertices.push_back(Eigen::Vector3f(NAN, 0.f, 0.f));
  auto n = EvaluateReconstruction(nan_cloud, gt, Options(1000));
  ASSERT_TRUE(n.ok()) << n.status().ToString();
  EXPECT_EQ(n->rec_samples, cloud.vertices.size());
  EXPECT_LT(n->accuracy.max, 1e-6);
  o = Options(1000);
  o.thresholds_m = {-1};
  EXPECT_FALSE(EvaluateReconstruction(gt, gt, o).ok());
}

}  // namespace
}  // namespace semslam::eval
