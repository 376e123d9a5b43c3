// Tests of libs/mapping on analytic scenes: depth images are rendered here by exact ray casting
// against planes and boxes, so the true surface is known.
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "analytic_scene.h"
#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/label_set.h"
#include "semslam/mapping/integrator.h"
#include "semslam/mapping/map_io.h"
#include "semslam/mapping/mesher.h"
#include "semslam/mapping/semantic.h"
#include "semslam/mapping/tsdf_map.h"
#include "test_paths.h"

namespace semslam::mapping {
namespace {

TsdfMap Fuse(IntegratorType type, double voxel, const std::vector<RenderedFrame>& frames, bool labels = false,
             std::vector<uint16_t> skip = {}) {
  IntegratorOptions o;
  o.type = type;
  o.truncation_voxels = 3.0;
  o.max_depth_m = 6.0;
  o.skip_classes = std::move(skip);
  TsdfIntegrator integrator(o);
  TsdfMap map(voxel);
  for (const auto& f : frames) {
    auto stats = integrator.Integrate(InputOf(f, labels), &map);
    EXPECT_TRUE(stats.ok()) << stats.status().ToString();
  }
  return map;
}

std::vector<RenderedFrame> RenderViews(const Scene& scene) {
  std::vector<RenderedFrame> frames;
  for (const Rigid3d& pose : ViewPoses()) frames.push_back(Render(scene, pose));
  return frames;
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

// ---- Accuracy: every integrator, the mesh lies on the true surface -------------------------------
class IntegratorAccuracy : public ::testing::TestWithParam<IntegratorType> {};

TEST_P(IntegratorAccuracy, MeshVerticesLieOnTheTrueSurface) {
  const Scene scene;
  const auto frames = RenderViews(scene);
  const double voxel = 0.04;
  TsdfMap map = Fuse(GetParam(), voxel, frames);
  const Mesh mesh = ExtractMesh(map);
  ASSERT_TRUE(mesh.Validate().ok());
  ASSERT_GT(mesh.num_vertices(), 500u);
  // Away from the box's edges and the floor-wall corner, in the central part of the scene that
  // every view sees at a moderate incidence angle (grazing, far views of the floor blur the
  // surface by up to a pixel footprint), the surface is planar and the fused zero crossing is
  // exact up to interpolation: a small fraction of a voxel. Within a truncation distance of a convex
  // edge a TSDF is known to bulge (rays passing the edge write negative distances behind it), by
  // less than the truncation band.
  const double trunc = 3.0 * voxel;
  std::vector<double> err_planar, err_all;
  for (const auto& v : mesh.vertices) {
    const Eigen::Vector3d p = v.cast<double>();
    const double e = scene.SurfaceDistance(p) / voxel;
    err_all.push_back(e);
    if (scene.EdgeDistance(p) > trunc && std::abs(p.y()) < 1.2) err_planar.push_back(e);
  }
  ASSERT_GT(err_planar.size(), 2000u);
  EXPECT_LT(Quantile(err_planar, 0.5), 0.05) << IntegratorTypeName(GetParam());
  // The fast integrator drops rays by design (one per half-voxel cell, rays cut short where other
  // rays already were), so fewer measurements average per voxel: it gets a wider bound.
  const bool fast = GetParam() == IntegratorType::kFast;
  EXPECT_LT(Quantile(err_planar, 0.99), fast ? 0.3 : 0.2) << IntegratorTypeName(GetParam());
  EXPECT_LT(Quantile(err_planar, 1.0), fast ? 0.75 : 0.5) << IntegratorTypeName(GetParam());
  EXPECT_LT(Quantile(err_all, 0.95), 0.5) << IntegratorTypeName(GetParam());
  EXPECT_LT(Quantile(err_all, 1.0), 3.0) << IntegratorTypeName(GetParam());
  // The box top (z = 0.5, seen from every view) is reconstructed: mesh vertices cover it.
  int top = 0;
  for (const auto& v : mesh.vertices)
    if (std::abs(v.z() - 0.5) < 0.01 && v.x() > 0.35 && v.x() < 0.85 && std::abs(v.y()) < 0.25) ++top;
  const double top_area_voxels = (0.5 * 0.5) / (voxel * voxel);
  EXPECT_GT(top, 0.8 * top_area_voxels) << IntegratorTypeName(GetParam());
  // Colour is fused: the box top has the table colour.
  const auto table_rgb = IndoorLabelSet().Color(indoor::kTable);
  int right = 0, total = 0;
  for (size_t i = 0; i < mesh.num_vertices(); ++i) {
    const auto& v = mesh.vertices[i];
    if (std::abs(v.z() - 0.5) < 0.01 && v.x() > 0.4 && v.x() < 0.8 && std::abs(v.y()) < 0.2) {
      ++total;
      right += mesh.colors[i] == table_rgb ? 1 : 0;
    }
  }
  EXPECT_GT(total, 0);
  EXPECT_EQ(right, total);
}

INSTANTIATE_TEST_SUITE_P(AllIntegrators, IntegratorAccuracy,
                         ::testing::Values(IntegratorType::kSimple, IntegratorType::kMerged, IntegratorType::kFast,
                                           IntegratorType::kProjective),
                         [](const auto& info) { return std::string(IntegratorTypeName(info.param)); });

// The projective integrator's AVX2 kernel (on CPUs that have it) and its portable scalar loop fuse
// the same measurements: both maps hold the same voxels, and weights and distances agree up to
// float rounding except where float rounding puts a voxel's projection on the other side of a pixel border
// (then it reads the neighbouring pixel's depth). The scalar map alone also meets the accuracy bound.
TEST(Integrator, ProjectiveSimdAndScalarPathsAgree) {
  const Scene scene;
  const auto frames = RenderViews(scene);
  const double voxel = 0.04;
  TsdfMap maps[2] = {TsdfMap(voxel), TsdfMap(voxel)};
  for (int simd = 0; simd < 2; ++simd) {
    IntegratorOptions o;
    o.type = IntegratorType::kProjective;
    o.truncation_voxels = 3.0;
    o.max_depth_m = 6.0;
    o.use_simd = simd == 1;
    TsdfIntegrator integrator(o);
    for (const auto& f : frames) ASSERT_TRUE(integrator.Integrate(InputOf(f), &maps[simd]).ok());
  }
  size_t observed = 0, same = 0, missing = 0;
  maps[0].ForEachBlock([&](const Block& b) {
    for (int z = 0; z < kBlockSize; ++z)
      for (int y = 0; y < kBlockSize; ++y)
        for (int x = 0; x < kBlockSize; ++x) {
          const TsdfVoxel& v = b.voxel(x, y, z);
          if (v.weight <= 0.0f) continue;
          ++observed;
          const TsdfVoxel* o = maps[1].FindVoxel(
              VoxelIndex(b.index.x * kBlockSize + x, b.index.y * kBlockSize + y, b.index.z * kBlockSize + z));
          if (o == nullptr) {
            ++missing;
            continue;
          }
          // Float rounding of the voxel position (~1e-7 relative) moves distances by ~1e-6 m and
          // drop-off weights by ~1e-5; a different pixel moves them by far more.
          if (std::abs(o->weight - v.weight) <= 1e-4f * std::max(1.0f, v.weight) &&
              std::abs(o->distance - v.distance) <= 1e-5f)
            ++same;
        }
  });
  ASSERT_GT(observed, 10000u);
  EXPECT_EQ(maps[0].num_blocks(), maps[1].num_blocks());
  EXPECT_LE(missing, observed / 1000);
  EXPECT_GE(same, observed - observed / 100) << same << " of " << observed << ", " << missing << " missing";
  const Mesh mesh = ExtractMesh(maps[0]);
  std::vector<double> err;
  for (const auto& v : mesh.vertices)
    if (scene.EdgeDistance(v.cast<double>()) > 3.0 * voxel && std::abs(v.y()) < 1.2)
      err.push_back(scene.SurfaceDistance(v.cast<double>()) / voxel);
  ASSERT_GT(err.size(), 2000u);
  EXPECT_LT(Quantile(err, 0.5), 0.05);
  EXPECT_LT(Quantile(err, 0.99), 0.2);
}

TEST(Integrator, InverseSquareWeightingAndCarvingStayAccurate) {
  const Scene scene;
  const auto frames = RenderViews(scene);
  for (IntegratorType type : {IntegratorType::kSimple, IntegratorType::kProjective}) {
    IntegratorOptions o;
    o.type = type;
    o.truncation_m = 0.1;
    o.weighting = WeightingMode::kInverseSquareDepth;
    o.space_carving = true;
    o.max_depth_m = 6.0;
    TsdfIntegrator integrator(o);
    TsdfMap map(0.04);
    for (const auto& f : frames) ASSERT_TRUE(integrator.Integrate(InputOf(f), &map).ok());
    const Mesh mesh = ExtractMesh(map);
    ASSERT_GT(mesh.num_vertices(), 500u);
    std::vector<double> err;
    for (const auto& v : mesh.vertices)
      if (scene.EdgeDistance(v.cast<double>()) > 0.1 && std::abs(v.y()) < 1.2)
        err.push_back(scene.SurfaceDistance(v.cast<double>()) / 0.04);
    EXPECT_LT(Quantile(err, 0.99), 0.2) << IntegratorTypeName(type);
    // Carving fills the free space in front of the surface: voxels near the camera are observed.
    const Eigen::Vector3d near_cam = frames[0].world_from_cam * Eigen::Vector3d(0, 0, 0.3);
    const TsdfVoxel* v = map.FindVoxel(map.VoxelIndexOf(near_cam));
    ASSERT_NE(v, nullptr) << IntegratorTypeName(type);
    EXPECT_GT(v->weight, 0.0f);
    EXPECT_NEAR(v->distance, 0.1f, 1e-5);
  }
}

TEST(Integrator, DepthOutsideTheRangeLeavesTheMapEmpty) {
  const Scene scene;
  RenderedFrame f = Render(scene, ViewPoses()[0]);
  for (float& d : f.depth.buffer()) d *= 1000.0f;  // as if millimetres were read as metres
  IntegratorOptions o;
  TsdfIntegrator integrator(o);
  TsdfMap map(0.05);
  auto stats = integrator.Integrate(InputOf(f), &map);
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->valid_pixels, 0u);
  EXPECT_TRUE(map.empty());
}

TEST(Integrator, RejectsBadInput) {
  const Scene scene;
  RenderedFrame f = Render(scene, ViewPoses()[0]);
  TsdfMap map(0.05);
  {
    IntegratorOptions o;
    o.max_depth_m = 0.05;
    EXPECT_FALSE(o.Check().ok());
    o = IntegratorOptions();
    o.truncation_voxels = 0;
    EXPECT_FALSE(o.Check().ok());
  }
  TsdfIntegrator integrator(IntegratorOptions{});
  LabelImage small(80, 60, 1, 0);
  FrameInput in = InputOf(f);
  in.labels = &small;
  auto r = integrator.Integrate(in, &map);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("label image is 80x60"), std::string::npos) << r.status().message();
  in = InputOf(f);
  in.camera.width = 100;
  EXPECT_FALSE(integrator.Integrate(in, &map).ok());
}

// ---- Skipped classes ------------------------------------------------------------------------------
TEST(Integrator, SkippedClassesLeaveNoSurface) {
  Scene scene;
  scene.box.label = indoor::kPerson;
  const auto frames = RenderViews(scene);
  for (IntegratorType type : {IntegratorType::kProjective, IntegratorType::kSimple}) {
    TsdfMap map = Fuse(type, 0.04, frames, /*labels=*/true, {indoor::kPerson});
    const Mesh mesh = ExtractMesh(map);
    ASSERT_GT(mesh.num_vertices(), 200u);  // floor and wall remain
    int near_box = 0;
    for (const auto& v : mesh.vertices) {
      const Eigen::Vector3d p = v.cast<double>();
      const Eigen::Vector3d c = 0.5 * (scene.box.lo + scene.box.hi), h = 0.5 * (scene.box.hi - scene.box.lo);
      const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
      // Within 1 voxel of the box but not on the floor plane.
      if (q.maxCoeff() < 0.04 && p.z() > 0.06) ++near_box;
    }
    EXPECT_EQ(near_box, 0) << IntegratorTypeName(type);
    // Control: without skipping, the box is there.
    TsdfMap with = Fuse(type, 0.04, frames, true, {});
    const Mesh mesh_with = ExtractMesh(with);
    int box_vertices = 0;
    for (const auto& v : mesh_with.vertices) box_vertices += (std::abs(v.z() - 0.5) < 0.01) ? 1 : 0;
    EXPECT_GT(box_vertices, 50) << IntegratorTypeName(type);
  }
}

// ---- Semantic fusion ------------------------------------------------------------------------------
// Naive oracle: the full N-class posterior, updated by multiplying likelihoods.
struct FullPosterior {
  std::vector<double> p;
  explicit FullPosterior(int n) : p(n, 1.0 / n) {}
  void Fuse(uint16_t label, double prob) {
    const int n = static_cast<int>(p.size());
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      p[i] *= (i == label) ? prob : (1.0 - prob) / (n - 1);
      sum += p[i];
    }
    for (double& v : p) v /= sum;
  }
  int Argmax() const { return static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin()); }
};

TEST(Semantic, ConfidentMinorityBeatsUnsureMajority) {
  // 3 measurements "chair" at 0.6, 2 measurements "sofa" at 0.9, 20 classes. Posterior:
  //   chair: 0.6^3 (0.1/19)^2 = 5.98e-6, sofa: 0.9^2 (0.4/19)^3 = 7.56e-6  -> sofa wins.
  SemanticOptions o;
  SemanticVoxel v;
  for (int i = 0; i < 3; ++i) FuseLabel(o, indoor::kChair, 0.6f, &v);
  for (int i = 0; i < 2; ++i) FuseLabel(o, indoor::kSofa, 0.9f, &v);
  const LabelPosterior post = MostLikelyLabel(v, 20);
  EXPECT_EQ(post.label, indoor::kSofa);
  const double chair = std::pow(0.6, 3) * std::pow(0.1 / 19, 2);
  const double sofa = std::pow(0.9, 2) * std::pow(0.4 / 19, 3);
  const double other = std::pow(0.4 / 19, 3) * std::pow(0.1 / 19, 2);
  EXPECT_NEAR(post.probability, sofa / (chair + sofa + 18 * other), 1e-4);
  EXPECT_NEAR(LabelProbabilityOf(v, indoor::kChair, 20), chair / (chair + sofa + 18 * other), 1e-4);
}

TEST(Semantic, TopKMatchesTheFullPosteriorOracle) {
  std::mt19937 rng(7);
  SemanticOptions o;
  o.num_classes = 12;
  for (int trial = 0; trial < 200; ++trial) {
    SemanticVoxel v;
    FullPosterior oracle(12);
    // Up to kSemanticTopK distinct labels: the top-k table is then exact.
    std::vector<uint16_t> labels;
    for (int i = 0; i < kSemanticTopK; ++i) labels.push_back(static_cast<uint16_t>(1 + rng() % 11));
    const int n = 1 + rng() % 12;
    for (int i = 0; i < n; ++i) {
      const uint16_t l = labels[rng() % labels.size()];
      const float p = 0.2f + 0.75f * static_cast<float>(rng() % 1000) / 1000.0f;
      FuseLabel(o, l, p, &v);
      oracle.Fuse(l, ClampMeasurementProbability(o, p));
    }
    const LabelPosterior post = MostLikelyLabel(v, 12);
    const int best = oracle.Argmax();
    EXPECT_NEAR(post.probability, oracle.p[best], 1e-4) << trial;
    std::vector<double> sorted = oracle.p;
    std::sort(sorted.rbegin(), sorted.rend());
    if (sorted[0] > 1.01 * sorted[1]) {
      EXPECT_EQ(post.label, best) << trial;
    }
    for (uint16_t l : labels) EXPECT_NEAR(LabelProbabilityOf(v, l, 12), oracle.p[l], 1e-4) << trial;
  }
}

TEST(Semantic, BoundedTableKeepsTheLikelyLabels) {
  // More distinct labels than slots: the dominant label survives and wins.
  SemanticOptions o;
  SemanticVoxel v;
  for (int round = 0; round < 3; ++round) {
    for (uint16_t l = 1; l <= 8; ++l) FuseLabel(o, l, 0.5f, &v);
    FuseLabel(o, indoor::kShelf, 0.9f, &v);
  }
  EXPECT_EQ(MostLikelyLabel(v, 20).label, indoor::kShelf);
}

TEST(Semantic, FullDistributionUpdate) {
  // One distribution measurement {a: 0.7, b: 0.2}: the posterior equals the measurement with the
  // remaining 0.1 spread over the 18 other classes.
  SemanticOptions o;
  SemanticVoxel v;
  const LabelProbability d[2] = {{indoor::kBed, 0.7f}, {indoor::kSofa, 0.2f}};
  FuseDistribution(o, d, 2, &v);
  EXPECT_EQ(MostLikelyLabel(v, 20).label, indoor::kBed);
  EXPECT_NEAR(LabelProbabilityOf(v, indoor::kBed, 20), 0.7, 1e-4);
  EXPECT_NEAR(LabelProbabilityOf(v, indoor::kSofa, 20), 0.2, 1e-4);
  EXPECT_NEAR(LabelProbabilityOf(v, indoor::kChair, 20), 0.1 / 18, 1e-5);
  // Second measurement {sofa: 0.9}: posterior ~ prior * likelihood.
  const LabelProbability d2[1] = {{indoor::kSofa, 0.9f}};
  FuseDistribution(o, d2, 1, &v);
  const double bed = 0.7 * (0.1 / 19), sofa = 0.2 * 0.9, other = (0.1 / 18) * (0.1 / 19);
  EXPECT_NEAR(LabelProbabilityOf(v, indoor::kSofa, 20), sofa / (bed + sofa + 18 * other), 1e-4);
}

TEST(Semantic, InstanceVotes) {
  SemanticVoxel v;
  FuseInstance(3, &v);
  FuseInstance(3, &v);
  FuseInstance(5, &v);
  EXPECT_EQ(v.instance, 3u);
  FuseInstance(5, &v);
  FuseInstance(5, &v);
  EXPECT_EQ(v.instance, 5u);
}

TEST(Semantic, FusedPlaneTakesTheHighestPosteriorLabel) {
  // A wall seen 5 times: 3 frames say chair with confidence 0.6, 2 frames sofa with 0.9.
  // Majority voting would pick chair; the Bayesian posterior picks sofa (see above).
  Scene scene;
  const Rigid3d pose = LookAt(Eigen::Vector3d(1.0, 0.0, 1.0), Eigen::Vector3d(2.5, 0.0, 1.0));
  RenderedFrame f = Render(scene, pose);
  ConfidenceImage conf(f.depth.width(), f.depth.height(), 1, 0.0f);
  LabelImage lab(f.depth.width(), f.depth.height(), 1, 0);
  TsdfIntegrator integrator(IntegratorOptions{});
  TsdfMap map(0.05);
  for (int i = 0; i < 5; ++i) {
    const bool chair = i % 2 == 0;  // frames 0, 2, 4
    for (size_t k = 0; k < lab.num_pixels(); ++k) {
      lab.data()[k] = chair ? indoor::kChair : indoor::kSofa;
      conf.data()[k] = chair ? 0.6f : 0.9f;
    }
    FrameInput in = InputOf(f);
    in.labels = &lab;
    in.confidence = &conf;
    ASSERT_TRUE(integrator.Integrate(in, &map).ok());
  }
  const Mesh mesh = ExtractMesh(map);
  ASSERT_TRUE(mesh.has_labels());
  ASSERT_GT(mesh.num_vertices(), 100u);
  const double chair = std::pow(0.6, 3) * std::pow(0.1 / 19, 2);
  const double sofa = std::pow(0.9, 2) * std::pow(0.4 / 19, 3);
  const double other = std::pow(0.4 / 19, 3) * std::pow(0.1 / 19, 2);
  for (size_t i = 0; i < mesh.num_vertices(); ++i) {
    ASSERT_EQ(mesh.labels[i], indoor::kSofa) << i;
    ASSERT_NEAR(mesh.confidences[i], sofa / (chair + sofa + 18 * other), 1e-3) << i;
  }
}

// Top-k distributions versus their argmax: 4 frames measure {chair 0.5, sofa 0.45, rest 0.05}
// and 2 frames {table 0.5, sofa 0.45, rest 0.05}. Fusing only the argmax labels (confidence 0.5)
// never hears of sofa: chair (4 votes) beats table (2). Fusing the distributions, sofa's steady
// second place wins: sofa 0.45^6 vs chair 0.5^4 (0.05/18)^2. The oracle multiplies the full
// 20-class likelihoods (the rest mass spread evenly over the unlisted classes).
TEST(Semantic, TopkDistributionsAndArgmaxGiveDifferentKnownAnswers) {
  Scene scene;
  const Rigid3d pose = LookAt(Eigen::Vector3d(1.0, 0.0, 1.0), Eigen::Vector3d(2.5, 0.0, 1.0));
  RenderedFrame f = Render(scene, pose);
  const int n = 20;
  auto frame_type_a = [](int i) { return i % 3 != 2; };  // frames 0, 1, 3, 4: a; 2, 5: b
  // Oracle posteriors over all 20 classes.
  std::vector<double> post_topk(n, 1.0 / n), post_argmax(n, 1.0 / n);
  for (int i = 0; i < 6; ++i) {
    const uint16_t first = frame_type_a(i) ? indoor::kChair : indoor::kTable;
    for (int c = 0; c < n; ++c) {
      post_topk[c] *= c == first ? 0.5 : (c == indoor::kSofa ? 0.45 : 0.05 / 18);
      post_argmax[c] *= c == first ? 0.5 : 0.5 / 19;
    }
  }
  auto normalize = [](std::vector<double>* p) {
    double sum = 0;
    for (double v : *p) sum += v;
    for (double& v : *p) v /= sum;
  };
  normalize(&post_topk);
  normalize(&post_argmax);
  ASSERT_GT(post_topk[indoor::kSofa], 0.99);  // the constructed case is unambiguous
  ASSERT_GT(post_argmax[indoor::kChair], 0.99);

  for (bool use_topk : {false, true}) {
    TsdfIntegrator integrator(IntegratorOptions{});
    TsdfMap map(0.05);
    LabelImage lab(f.depth.width(), f.depth.height(), 1, 0);
    ConfidenceImage conf(f.depth.width(), f.depth.height(), 1, 0.5f);
    LabelDistributionImage dist;
    dist.width = f.depth.width();
    dist.height = f.depth.height();
    dist.k = 2;
    for (int i = 0; i < 6; ++i) {
      const uint16_t first = frame_type_a(i) ? indoor::kChair : indoor::kTable;
      std::fill(lab.buffer().begin(), lab.buffer().end(), first);
      dist.entries.assign(lab.num_pixels() * 2, LabelProbability{});
      for (size_t k = 0; k < lab.num_pixels(); ++k) {
        dist.entries[2 * k] = {first, 0.5f};
        dist.entries[2 * k + 1] = {indoor::kSofa, 0.45f};
      }
      FrameInput in = InputOf(f);
      in.labels = &lab;
      if (use_topk)
        in.distributions = &dist;
      else
        in.confidence = &conf;
      ASSERT_TRUE(integrator.Integrate(in, &map).ok());
    }
    const Mesh mesh = ExtractMesh(map);
    ASSERT_TRUE(mesh.has_labels());
    ASSERT_GT(mesh.num_vertices(), 100u);
    const uint16_t expected = use_topk ? indoor::kSofa : indoor::kChair;
    const double expected_p = use_topk ? post_topk[indoor::kSofa] : post_argmax[indoor::kChair];
    for (size_t i = 0; i < mesh.num_vertices(); ++i) {
      ASSERT_EQ(mesh.labels[i], expected) << i << (use_topk ? " topk" : " argmax");
      ASSERT_NEAR(mesh.confidences[i], expected_p, 1e-3) << i;
    }
    // The runner-up's posterior too (sofa under argmax was never measured: 1/19 of the rest).
    const VoxelIndex v = map.VoxelIndexOf(Eigen::Vector3d(2.5 - 0.025, 0.0, 1.0));
    const SemanticVoxel* sv = map.FindSemanticVoxel(v);
    ASSERT_NE(sv, nullptr);
    EXPECT_NEAR(LabelProbabilityOf(*sv, indoor::kSofa, n),
                use_topk ? post_topk[indoor::kSofa] : post_argmax[indoor::kSofa], 1e-4);
    EXPECT_NEAR(LabelProbabilityOf(*sv, indoor::kTable, n),
                use_topk ? post_topk[indoor::kTable] : post_argmax[indoor::kTable], 1e-4);
  }
}

TEST(Semantic, InstancesAndSemanticColors) {
  Scene scene;
  const auto frames = RenderViews(scene);
  TsdfIntegrator integrator(IntegratorOptions{});
  TsdfMap map(0.04);
  for (const auto& f : frames) {
    LabelImage inst(f.labels.width(), f.labels.height(), 1, 0);
    for (size_t k = 0; k < inst.num_pixels(); ++k) inst.data()[k] = f.labels.data()[k] == indoor::kTable ? 7 : 0;
    FrameInput in = InputOf(f, true);
    in.instances = &inst;
    ASSERT_TRUE(integrator.Integrate(in, &map).ok());
  }
  MesherOptions mo;
  mo.color_mode = MeshColorMode::kSemantic;
  const Mesh mesh = ExtractMesh(map, mo);
  ASSERT_TRUE(mesh.has_instances());
  int top = 0;
  for (size_t i = 0; i < mesh.num_vertices(); ++i) {
    const auto& v = mesh.vertices[i];
    if (std::abs(v.z() - 0.5) < 0.01 && v.x() > 0.4 && v.x() < 0.8 && std::abs(v.y()) < 0.2) {
      ++top;
      EXPECT_EQ(mesh.labels[i], indoor::kTable);
      EXPECT_EQ(mesh.instances[i], 7u);
      EXPECT_EQ(mesh.colors[i], IndoorLabelSet().Color(indoor::kTable));
    }
    if (std::abs(v.x() - 2.5) < 0.01 && v.z() > 0.8) {
      EXPECT_EQ(mesh.labels[i], indoor::kWall);
    }
  }
  EXPECT_GT(top, 20);
}

// ---- Mesher ------------------------------------------------------------------------------------
TEST(Mesher, SphereIsWatertightAndFacesOutward) {
  const double voxel = 0.05, radius = 0.37;
  const Eigen::Vector3d center(0.013, -0.021, 0.007);
  TsdfMap map(voxel);
  for (int bz = -2; bz < 2; ++bz)
    for (int by = -2; by < 2; ++by)
      for (int bx = -2; bx < 2; ++bx) {
        Block* b = map.AllocateBlock({bx, by, bz});
        for (int z = 0; z < kBlockSize; ++z)
          for (int y = 0; y < kBlockSize; ++y)
            for (int x = 0; x < kBlockSize; ++x) {
              const Eigen::Vector3d p =
                  map.VoxelCenter(VoxelIndex(bx * kBlockSize + x, by * kBlockSize + y, bz * kBlockSize + z));
              TsdfVoxel& v = b->voxel(x, y, z);
              v.distance = static_cast<float>((p - center).norm() - radius);
              v.weight = 1.0f;
            }
      }
  const Mesh mesh = ExtractMesh(map);
  ASSERT_TRUE(mesh.Validate().ok());
  ASSERT_GT(mesh.num_faces(), 500u);
  // Every undirected edge is shared by exactly two faces, with opposite directions.
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
  for (const auto& [e, n] : directed) {
    EXPECT_EQ(n, 1);
    EXPECT_EQ(directed.count({e.second, e.first}), 1u);
  }
  double area = 0;
  for (size_t i = 0; i < mesh.num_faces(); ++i) {
    const auto& f = mesh.faces[i];
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    area += 0.5 * n.norm();
    if (n.norm() > 1e-9) {
      EXPECT_GT(n.dot((a + b + c) / 3 - center), 0.0);
    }
  }
  EXPECT_NEAR(area, 4 * M_PI * radius * radius, 0.03 * 4 * M_PI * radius * radius);
  for (const auto& v : mesh.vertices) EXPECT_NEAR((v.cast<double>() - center).norm(), radius, 0.1 * voxel);
  // Every vertex is used and unique (welded).
  std::set<std::tuple<float, float, float>> unique;
  for (const auto& v : mesh.vertices) unique.insert({v.x(), v.y(), v.z()});
  EXPECT_EQ(unique.size(), mesh.num_vertices());
}

TEST(Mesher, IncrementalUpdatesEqualAFullRemesh) {
  const Scene scene;
  const auto frames = RenderViews(scene);
  TsdfIntegrator integrator(IntegratorOptions{});
  TsdfMap map(0.04);
  Mesher mesher;
  for (const auto& f : frames) {
    ASSERT_TRUE(integrator.Integrate(InputOf(f), &map).ok());
    EXPECT_GT(mesher.Update(&map), 0u);
  }
  EXPECT_EQ(mesher.Update(&map), 0u);  // nothing changed since
  const Mesh incremental = mesher.Extract();
  const Mesh full = ExtractMesh(map);
  ASSERT_EQ(incremental.num_vertices(), full.num_vertices());
  ASSERT_EQ(incremental.num_faces(), full.num_faces());
  EXPECT_EQ(incremental.vertices, full.vertices);
  EXPECT_EQ(incremental.faces, full.faces);
  EXPECT_EQ(incremental.colors, full.colors);
}

TEST(Mesher, MinimumWeightHidesBarelySeenVoxels) {
  const Scene scene;
  const auto frames = RenderViews(scene);
  TsdfMap map = Fuse(IntegratorType::kProjective, 0.04, frames);
  MesherOptions strict;
  strict.min_weight = 1000.0f;  // more than any voxel has
  EXPECT_EQ(ExtractMesh(map, strict).num_faces(), 0u);
  MesherOptions loose;
  EXPECT_GT(ExtractMesh(map, loose).num_faces(), 0u);
  MesherOptions bad;
  bad.min_weight = 0.0f;
  EXPECT_FALSE(bad.Check().ok());
}

// ---- Save / reload ---------------------------------------------------------------------------
TEST(MapIo, SaveReloadIsLossless) {
  const Scene scene;
  const auto frames = RenderViews(scene);
  TsdfIntegrator integrator(IntegratorOptions{});
  TsdfMap map(0.04);
  for (const auto& f : frames) {
    ConfidenceImage conf(f.labels.width(), f.labels.height(), 1, 0.7f);
    FrameInput in = InputOf(f, true);
    in.confidence = &conf;
    in.instances = &f.labels;
    ASSERT_TRUE(integrator.Integrate(in, &map).ok());
  }
  // Drop the semantic layer of one block so both kinds of blocks are stored.
  map.FindBlock(map.SortedBlockIndices().front())->semantic.reset();
  const auto dir = testing::ScratchDir();
  ASSERT_TRUE(SaveMap(dir / "map.tsdf", map).ok());
  auto loaded = LoadMap(dir / "map.tsdf");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_TRUE(*loaded == map);
  EXPECT_EQ(loaded->num_blocks(), map.num_blocks());
  EXPECT_EQ(loaded->semantic_num_classes(), 20);
  const Mesh a = ExtractMesh(map), b = ExtractMesh(*loaded);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.labels, b.labels);
  // Control: a changed voxel is detected.
  loaded->FindBlock(loaded->SortedBlockIndices().back())->voxels[3].weight += 1.0f;
  EXPECT_FALSE(*loaded == map);
  // A truncated file is an error naming the file.
  const auto content = std::filesystem::file_size(dir / "map.tsdf");
  std::filesystem::resize_file(dir / "map.tsdf", content - 100);
  auto bad = LoadMap(dir / "map.tsdf");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("map.tsdf"), std::string::npos);
  EXPECT_NE(bad.status().message().find("truncated"), std::string::npos);
}

}  // namespace
}  // namespace semslam::mapping
