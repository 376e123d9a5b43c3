#include "semslam/mvs/patch_match.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mvs_test_scene.h"
#include "semslam/mvs/consistency.h"
#include "semslam/mvs/search_domain.h"
#include "semslam/synth/renderer.h"

namespace semslam::mvs {
namespace {

using mvs_test::SmallTerrainSurvey;
using mvs_test::TerrainViews;

}  // namespace

namespace mvs_test {

const TerrainViews& SmallTerrainSurvey() {
  static const TerrainViews views = [] {
    TerrainViews v;
    synth::SynthOptions o;
    o.out_dir = "unused";  // PrepareSynth writes nothing
    o.scene = synth::SceneKind::kTerrain;
    o.trajectory = "survey_nadir";
    o.width = 160;
    o.height = 120;
    o.frames = 16;
    o.camera_rate_hz = 1.0;
    o.altitude_m = 60.0;
    o.terrain.size_m = 300.0;
    o.terrain.buildings = 0;
    o.terrain.trees = 0;
    o.terrain.texture_scale_m = 0.5;
    auto setup = synth::PrepareSynth(o);
    EXPECT_TRUE(setup.ok()) << setup.status().ToString();
    v.setup = std::move(*setup);
    const synth::Renderer renderer(v.setup.scene);
    const synth::RenderCamera cam(v.setup.camera);
    for (const int64_t t : v.setup.frame_stamps_ns) {
      const Rigid3d pose = v.setup.WorldFromCam(t);
      synth::RenderedFrame f = renderer.Render(cam, pose);
      v.images.push_back({GrayFloat(f.color), v.setup.camera, pose});
      v.depth.push_back(std::move(f.depth));
    }
    return v;
  }();
  return views;
}

}  // namespace mvs_test

namespace {

struct DepthScore {
  double within_1pct = 0;  // of the pixels with an estimate and true depth
  double density = 0;      // pixels with an estimate / pixels with true depth
};

DepthScore ScoreDepth(const DepthImage& est, const DepthImage& gt) {
  size_t valid = 0, est_n = 0, good = 0;
  for (size_t i = 0; i < gt.num_pixels(); ++i) {
    const float g = gt.data()[i], e = est.data()[i];
    if (!(g > 0)) continue;
    ++valid;
    if (!(e > 0)) continue;
    ++est_n;
    good += std::abs(e - g) <= 0.01f * g ? 1 : 0;
  }
  return {est_n ? static_cast<double>(good) / est_n : 0.0, valid ? static_cast<double>(est_n) / valid : 0.0};
}

PatchMatchOptions TestPatchMatchOptions() {
  PatchMatchOptions o;
  o.iterations = 4;
  o.num_threads = 2;
  return o;
}

std::vector<MvsImage> SourcesAround(const TerrainViews& v, size_t ref) {
  // 3 and 6 frames apart: 18 m and 36 m baselines at ~60 m depth.
  return {v.images[ref - 2], v.images[ref + 2], v.images[ref - 4], v.images[ref + 4]};
}

TEST(PatchMatch, RecoversTerrainDepthWithinOnePercentGlobalAndDynamicDomain) {
  const TerrainViews& v = SmallTerrainSurvey();
  const size_t ref = 7;
  const std::vector<MvsImage> sources = SourcesAround(v, ref);
  const PatchMatchOptions o = TestPatchMatchOptions();

  const DepthDomain global = GlobalDomain(160, 120, 20.0, 200.0);
  auto res_global = RunPatchMatch(v.images[ref], sources, global, o);
  ASSERT_TRUE(res_global.ok()) << res_global.status().ToString();

  // Sparse points as SfM would leave them: true depth of a neighbour at every 8th pixel.
  const std::vector<Eigen::Vector3d> sparse =
      PointsFromDepth(v.depth[ref + 2], v.setup.camera, v.images[ref + 2].world_from_cam, 8);
  auto plane = FitPlaneRansac(sparse, PlaneRansacOptions{});
  ASSERT_TRUE(plane.ok()) << plane.status().ToString();
  const DepthDomain dynamic =
      DomainFromPlane(v.setup.camera, v.images[ref].world_from_cam, *plane, 20.0, 200.0, SearchDomainOptions{});
  auto res_dynamic = RunPatchMatch(v.images[ref], sources, dynamic, o);
  ASSERT_TRUE(res_dynamic.ok()) << res_dynamic.status().ToString();

  const double max_cost = 0.5;
  const DepthScore sg = ScoreDepth(ApplyCostLimit(res_global->depth, res_global->cost, max_cost), v.depth[ref]);
  const DepthScore sd = ScoreDepth(ApplyCostLimit(res_dynamic->depth, res_dynamic->cost, max_cost), v.depth[ref]);
  std::printf("global: within 1%% %.4f density %.4f | dynamic: within 1%% %.4f density %.4f\n", sg.within_1pct,
              sg.density, sd.within_1pct, sd.density);
  EXPECT_GE(sd.within_1pct, 0.85);
  EXPECT_GE(sd.density, 0.85);
  EXPECT_GE(sg.within_1pct, 0.7);
  // The 004 ablation: the dynamic domain is not worse than the global range in the same run.
  EXPECT_GE(sd.within_1pct * sd.density, sg.within_1pct * sg.density - 1e-9);
}

TEST(PatchMatch, PlaneSweepInitialisationAlsoConverges) {
  const TerrainViews& v = SmallTerrainSurvey();
  PatchMatchOptions o = TestPatchMatchOptions();
  o.sweep_planes = 24;
  o.iterations = 2;
  auto res = RunPatchMatch(v.images[7], SourcesAround(v, 7), GlobalDomain(160, 120, 20.0, 200.0), o);
  ASSERT_TRUE(res.ok()) << res.status().ToString();
  const DepthScore s = ScoreDepth(ApplyCostLimit(res->depth, res->cost, 0.5), v.depth[7]);
  EXPECT_GE(s.within_1pct, 0.7);
}

TEST(PatchMatch, SameResultForAnyThreadCount) {
  const TerrainViews& v = SmallTerrainSurvey();
  PatchMatchOptions o = TestPatchMatchOptions();
  o.iterations = 1;
  o.num_threads = 1;
  const std::vector<MvsImage> sources = {v.images[5], v.images[9]};
  auto a = RunPatchMatch(v.images[7], sources, GlobalDomain(160, 120, 20.0, 200.0), o);
  o.num_threads = 2;
  auto b = RunPatchMatch(v.images[7], sources, GlobalDomain(160, 120, 20.0, 200.0), o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a->depth == b->depth);
  EXPECT_TRUE(a->normal == b->normal);
}

// Coarse to fine (80x60, then 160x120): as accurate as the single-scale run's bar, and the same
// result for any thread count.
TEST(PatchMatch, CoarseToFineRecoversTerrainDepthAndIsThreadIndependent) {
  const TerrainViews& v = SmallTerrainSurvey();
  const size_t ref = 7;
  PatchMatchOptions o = TestPatchMatchOptions();
  o.pyramid_levels = 2;
  o.min_level_width_px = 80;
  const std::vector<Eigen::Vector3d> sparse =
      PointsFromDepth(v.depth[ref + 2], v.setup.camera, v.images[ref + 2].world_from_cam, 8);
  auto plane = FitPlaneRansac(sparse, PlaneRansacOptions{});
  ASSERT_TRUE(plane.ok()) << plane.status().ToString();
  const DepthDomain dynamic =
      DomainFromPlane(v.setup.camera, v.images[ref].world_from_cam, *plane, 20.0, 200.0, SearchDomainOptions{});
  auto a = RunPatchMatch(v.images[ref], SourcesAround(v, ref), dynamic, o);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  const DepthScore s = ScoreDepth(ApplyCostLimit(a->depth, a->cost, 0.5), v.depth[ref]);
  std::printf("coarse to fine: within 1%% %.4f density %.4f\n", s.within_1pct, s.density);
  EXPECT_GE(s.within_1pct, 0.85);
  EXPECT_GE(s.density, 0.85);
  o.num_threads = 1;
  auto b = RunPatchMatch(v.images[ref], SourcesAround(v, ref), dynamic, o);
  ASSERT_TRUE(b.ok());
  EXPECT_TRUE(a->depth == b->depth);
  EXPECT_TRUE(a->normal == b->normal);
  o.pyramid_levels = 0;
  EXPECT_EQ(RunPatchMatch(v.images[ref], SourcesAround(v, ref), dynamic, o).status().code(),
            StatusCode::kInvalidArgument);
}

// The geometric-consistency pass (COLMAP's geom_consistency) on keyframe 7 with keyframes 5 and 9
// as neighbours: its map agrees with theirs more often (more pixels pass the consistency filter)
// and is closer to the generator's depth than the photometric map it starts from, whatever the
// number of threads.
TEST(PatchMatchGeometric, NeighbouringMapsAgreeMoreAndTruthIsCloser) {
  const TerrainViews& v = SmallTerrainSurvey();
  const PatchMatchOptions o = TestPatchMatchOptions();
  const DepthDomain dom = GlobalDomain(160, 120, 20.0, 200.0);
  std::vector<PosedDepth> photometric;
  PatchMatchResult centre;
  for (const size_t ref : {size_t{5}, size_t{7}, size_t{9}}) {
    auto r = RunPatchMatch(v.images[ref], SourcesAround(v, ref), dom, o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    photometric.push_back({ApplyCostLimit(r->depth, r->cost, 0.5), v.setup.camera, v.images[ref].world_from_cam});
    if (ref == 7) centre = std::move(*r);
  }
  const std::vector<PosedDepth> neighbours = {photometric[0], photometric[2]};
  auto geo = RunPatchMatchGeometric(v.images[7], SourcesAround(v, 7), dom, o, centre, neighbours);
  ASSERT_TRUE(geo.ok()) << geo.status().ToString();
  const PosedDepth geo_map{ApplyCostLimit(geo->depth, geo->cost, 0.5), v.setup.camera, v.images[7].world_from_cam};
  const ConsistencyOptions f;
  const DepthScore before = ScoreDepth(FilterGeometricConsistency(photometric[1], neighbours, f), v.depth[7]);
  const DepthScore after = ScoreDepth(FilterGeometricConsistency(geo_map, neighbours, f), v.depth[7]);
  const DepthScore photo_raw = ScoreDepth(photometric[1].depth, v.depth[7]);
  const DepthScore geo_raw = ScoreDepth(geo_map.depth, v.depth[7]);
  std::printf("filtered: photometric within 1%% %.4f density %.4f | geometric within 1%% %.4f density %.4f\n",
              before.within_1pct, before.density, after.within_1pct, after.density);
  std::printf("cost limit only: photometric within 1%% %.4f | geometric within 1%% %.4f\n", photo_raw.within_1pct,
              geo_raw.within_1pct);
  EXPECT_GT(after.density, before.density + 0.03);
  EXPECT_GE(after.within_1pct, before.within_1pct);
  EXPECT_GT(geo_raw.within_1pct, photo_raw.within_1pct);
  PatchMatchOptions one_thread = o;  // the same maps for any number of threads
  one_thread.num_threads = 1;
  auto geo1 = RunPatchMatchGeometric(v.images[7], SourcesAround(v, 7), dom, one_thread, centre, neighbours);
  ASSERT_TRUE(geo1.ok());
  EXPECT_TRUE(geo1->depth == geo->depth);
  EXPECT_TRUE(geo1->normal == geo->normal);
  // Bad input: initial maps of another size, a neighbour whose depth is not its camera's size.
  PatchMatchResult small = centre;
  small.depth = DepthImage(80, 60, 1, 50.0f);
  EXPECT_EQ(RunPatchMatchGeometric(v.images[7], SourcesAround(v, 7), dom, o, small, neighbours).status().code(),
            StatusCode::kInvalidArgument);
  std::vector<PosedDepth> bad = neighbours;
  bad[0].depth = DepthImage(80, 60, 1, 50.0f);
  EXPECT_EQ(RunPatchMatchGeometric(v.images[7], SourcesAround(v, 7), dom, o, centre, bad).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(PatchMatch, RejectsBadInput) {
  const TerrainViews& v = SmallTerrainSurvey();
  const DepthDomain dom = GlobalDomain(160, 120, 20.0, 200.0);
  EXPECT_EQ(RunPatchMatch(v.images[7], {}, dom, PatchMatchOptions{}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(RunPatchMatch(v.images[7], {v.images[5]}, GlobalDomain(80, 60, 20.0, 200.0), PatchMatchOptions{})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  PatchMatchOptions bad;
  bad.top_k = 0;
  EXPECT_EQ(RunPatchMatch(v.images[7], {v.images[5]}, dom, bad).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(RunPatchMatch(v.images[7], {v.images[5]}, GlobalDomain(160, 120, 30.0, 20.0), PatchMatchOptions{})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
}

TEST(Consistency, KeepsAgreeingDepthAndDropsOutliers) {
  const TerrainViews& v = SmallTerrainSurvey();
  PosedDepth ref{v.depth[7], v.setup.camera, v.images[7].world_from_cam};
  PosedDepth other{v.depth[9], v.setup.camera, v.images[9].world_from_cam};
  // Corrupt a block of the reference by 5 %: those pixels must go, the others stay.
  for (int y = 40; y < 60; ++y)
    for (int x = 40; x < 60; ++x) ref.depth.at(x, y) *= 1.05f;
  ConsistencyOptions o;
  const DepthImage f = FilterGeometricConsistency(ref, {other}, o);
  int kept_bad = 0, kept_good = 0, good = 0;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      const bool bad = x >= 40 && x < 60 && y >= 40 && y < 60;
      if (bad) kept_bad += f.at(x, y) > 0;
      else if (x > 10 && x < 150) ++good, kept_good += f.at(x, y) > 0;
    }
  EXPECT_EQ(kept_bad, 0);
  EXPECT_GT(kept_good, 0.5 * good);
  o.min_consistent_views = 2;  // only one other view: nothing can be kept
  const DepthImage none = FilterGeometricConsistency(ref, {other}, o);
  EXPECT_EQ(ComputeDepthStats(none).valid, 0u);
  const DepthImage limited = ApplyCostLimit(ref.depth, Image<float>(160, 120, 1, 0.6f), 0.5);
  EXPECT_EQ(ComputeDepthStats(limited).valid, 0u);
}

}  // namespace
}  // namespace semslam::mvs
