// Loop closure (loop_closure.h): vocabulary train / save / load round trip and bounded parsing,
// keyframe-database retrieval and loop detection on rendered images against the simulated
// poses, no loop on a path without revisits, and the pose graph on a drifting chain.
#include "semslam/vio/loop_closure.h"

#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "semslam/core/file_util.h"
#include "test_paths.h"
#include "test_scene.h"

namespace semslam::vio {
namespace {

// Descriptors of `images` images: each draws from 60 random prototypes with 0-8 bits flipped.
std::vector<std::vector<OrbDescriptor>> LoopTestDescriptors(int images, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<OrbDescriptor> prototypes(60);
  for (auto& p : prototypes)
    for (auto& b : p) b = static_cast<uint8_t>(rng());
  std::vector<std::vector<OrbDescriptor>> out(images);
  for (int i = 0; i < images; ++i) {
    for (int k = 0; k < 80; ++k) {
      OrbDescriptor d = prototypes[rng() % prototypes.size()];
      const int flips = static_cast<int>(rng() % 9);
      for (int f = 0; f < flips; ++f) d[rng() % 32] ^= static_cast<uint8_t>(1u << (rng() % 8));
      out[i].push_back(d);
    }
  }
  return out;
}

TEST(LoopVocabulary, TrainSaveLoadRoundTrip) {
  const auto images = LoopTestDescriptors(20, 3);
  VocabularyOptions o;
  o.branching = 5;
  o.levels = 3;
  auto voc = Vocabulary::Train(images, o);
  ASSERT_TRUE(voc.ok()) << voc.status().ToString();
  EXPECT_GT(voc->num_words(), 30u);
  EXPECT_LE(voc->num_words(), 125u);
  const auto file = semslam::testing::ScratchDir() / "voc.bin";
  ASSERT_TRUE(voc->Save(file).ok());
  auto loaded = Vocabulary::Load(file);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->Serialize(), voc->Serialize());
  EXPECT_EQ(loaded->num_words(), voc->num_words());
  for (const auto& image : images) {
    for (const auto& d : image) EXPECT_EQ(loaded->WordOf(d), voc->WordOf(d));
    const BowVector a = voc->Transform(image), b = loaded->Transform(image);
    EXPECT_EQ(a, b);
    double sum = 0;
    for (const auto& [w, v] : a) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-6);
    EXPECT_NEAR(BowScore(a, a), 1.0, 1e-6);
  }
  // Two images share fewer words than an image with itself.
  EXPECT_LT(BowScore(voc->Transform(images[0]), voc->Transform(images[1])), 0.99);
}

TEST(LoopVocabulary, BoundedParseErrorsNameTheFile) {
  VocabularyOptions o;
  o.branching = 4;
  o.levels = 2;
  auto voc = Vocabulary::Train(LoopTestDescriptors(6, 5), o);
  ASSERT_TRUE(voc.ok());
  const std::string good = voc->Serialize();
  ASSERT_TRUE(Vocabulary::Parse(good, "v.bin").ok());
  auto expect_error = [](const std::string& bytes, const std::string& what) {
    auto r = Vocabulary::Parse(bytes, "bad_voc.bin");
    ASSERT_FALSE(r.ok()) << what;
    EXPECT_NE(r.status().message().find("bad_voc.bin"), std::string::npos) << r.status().message();
  };
  expect_error(good.substr(0, 10), "shorter than the header");
  expect_error(good.substr(0, good.size() - 1), "truncated node");
  expect_error(good + "x", "trailing byte");
  std::string magic = good;
  magic[0] = 'X';
  expect_error(magic, "magic");
  std::string huge = good;
  const uint32_t big = 0xFFFFFFFFu;
  std::memcpy(&huge[16], &big, 4);
  expect_error(huge, "node count beyond the bytes left");
  std::string k = good;
  k[8] = 1;
  expect_error(k, "branching 1");
  std::string children = good;
  children[20] = 5;  // root claims 5 children with branching 4
  expect_error(children, "more children than k");
  std::string leafroot = good;
  leafroot[20] = 0;
  expect_error(leafroot, "root without children");
  std::string weight = good;
  const float nan = std::nanf("");
  std::memcpy(&weight[20 + 37 + 33], &nan, 4);
  expect_error(weight, "NaN weight");
  auto missing = Vocabulary::Load(semslam::testing::ScratchDir() / "absent.bin");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("absent.bin"), std::string::npos);
}

// Rendered keyframes of the test room.
struct LoopTestFrames {
  Camera camera = Camera::Pinhole(320, 240, 260, 260, 159.5, 119.5);
  testing::TestScene scene;
  LoopFeatures Render(const Rigid3d& world_from_cam) const {
    ColorImage rgb;
    DepthImage depth;
    scene.Render(camera, world_from_cam, &rgb, &depth);
    return ExtractLoopFeatures(ToGray(rgb), depth, camera, OrbExtractionOptions{});
  }
};

// A pose looking around the room from its middle: yaw (about y) and a small sideways offset.
Rigid3d LoopTestPose(double yaw, double x) {
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY())), Eigen::Vector3d(x, 0.0, -0.8));
}

const Vocabulary& ShippedVocabulary() {
  static const Vocabulary voc = [] {
    auto v = Vocabulary::Load(semslam::testing::SourceDir() / "configs/vio/vocabulary.bin");
    EXPECT_TRUE(v.ok()) << v.status().ToString();
    return v.ok() ? *v : Vocabulary();
  }();
  return voc;
}

TEST(LoopDatabase, RetrievesTheKeyframeOfTheSameView) {
  const Vocabulary& voc = ShippedVocabulary();
  ASSERT_GT(voc.num_words(), 100u);
  LoopTestFrames frames;
  KeyframeDatabase db(voc.num_words());
  const int n = 8;
  for (int i = 0; i < n; ++i) db.Add(voc.Transform(frames.Render(LoopTestPose(i * 2 * M_PI / n, 0.0)).descriptors));
  for (int target : {1, 4, 6}) {
    const LoopFeatures query = frames.Render(LoopTestPose(target * 2 * M_PI / n + 0.06, 0.05));
    const auto results = db.Query(voc.Transform(query.descriptors), db.size(), 3);
    ASSERT_FALSE(results.empty());
    EXPECT_EQ(results[0].id, static_cast<size_t>(target));
    if (results.size() > 1) {
      EXPECT_GT(results[0].score, results[1].score);
    }
  }
  // max_id excludes recent entries.
  const auto limited = db.Query(voc.Transform(frames.Render(LoopTestPose(6 * 2 * M_PI / n, 0.0)).descriptors), 5, 8);
  for (const auto& r : limited) EXPECT_LT(r.id, 5u);
}

LoopDetectorOptions LoopTestDetectorOptions() {
  LoopDetectorOptions o;
  o.min_keyframe_gap = 5;
  o.min_time_gap_s = 0;
  return o;
}

// Keyframes every 30 deg of yaw, two full turns: the second turn revisits the first.
TEST(LoopDetector, AcceptsTheRevisitWithItsTruePose) {
  LoopTestFrames frames;
  LoopDetector detector(&ShippedVocabulary(), LoopTestDetectorOptions(), frames.camera);
  std::vector<Rigid3d> truth;
  std::vector<LoopConstraint> loops;
  for (int i = 0; i < 18; ++i) {
    truth.push_back(LoopTestPose(i * M_PI / 6 + (i >= 12 ? 0.05 : 0.0), i >= 12 ? 0.08 : 0.0));
    if (auto l = detector.AddKeyframe(static_cast<int64_t>(i) * 1000000000, frames.Render(truth.back())))
      loops.push_back(*l);
  }
  ASSERT_FALSE(loops.empty());
  EXPECT_EQ(detector.stats().accepted, loops.size());
  // Every second-turn keyframe but the first (temporal consistency needs two queries) finds the
  // same yaw one turn earlier; a keyframe of the first turn may match one 30 deg away.
  size_t second_turn = 0;
  for (const LoopConstraint& l : loops) {
    if (l.query >= 12 && l.match == l.query - 12) ++second_turn;
    EXPECT_GE(l.inliers, 30);
    const Rigid3d truth_rel = truth[l.match].Inverse() * truth[l.query];
    EXPECT_LT((l.match_from_query.translation - truth_rel.translation).norm(), 0.02);
    EXPECT_LT(l.match_from_query.rotation.angularDistance(truth_rel.rotation), 0.01);
  }
  EXPECT_GE(second_turn, 5u);
}

TEST(LoopDetector, NoLoopWithoutRevisits) {
  LoopTestFrames frames;
  LoopDetector detector(&ShippedVocabulary(), LoopTestDetectorOptions(), frames.camera);
  // Half a turn of yaw in 15 deg steps while moving sideways: keyframes 5 apart (the gap) look
  // 75 deg apart, more than the 63 deg field of view, so no eligible view overlaps the query.
  for (int i = 0; i < 12; ++i)
    EXPECT_FALSE(detector.AddKeyframe(static_cast<int64_t>(i) * 1000000000,
                                      frames.Render(LoopTestPose(i * M_PI / 12, -0.5 + 0.08 * i))));
  EXPECT_EQ(detector.stats().accepted, 0u);
}

// Relocalization: after a loss the new segment (keyframes 6..) looks where keyframe 4 looked,
// too recent for a loop query (min_keyframe_gap 5) but found through the same database.
TEST(LoopDetector, RelocalizesANewSegmentAgainstRecentKeyframes) {
  LoopTestFrames frames;
  LoopDetector detector(&ShippedVocabulary(), LoopTestDetectorOptions(), frames.camera);
  std::vector<Rigid3d> truth;
  for (int i = 0; i < 6; ++i) {
    truth.push_back(LoopTestPose(i * M_PI / 6, 0.0));
    EXPECT_FALSE(detector.AddKeyframe(static_cast<int64_t>(i) * 1000000000, frames.Render(truth.back())));
  }
  truth.push_back(LoopTestPose(4 * M_PI / 6 + 0.05, 0.06));
  const auto reloc = detector.AddRelocalizationKeyframe(6000000000, frames.Render(truth.back()), 6);
  ASSERT_TRUE(reloc.has_value());
  EXPECT_EQ(reloc->query, 6u);
  EXPECT_EQ(reloc->match, 4u);
  const Rigid3d truth_rel = truth[4].Inverse() * truth[6];
  EXPECT_LT((reloc->match_from_query.translation - truth_rel.translation).norm(), 0.02);
  EXPECT_LT(reloc->match_from_query.rotation.angularDistance(truth_rel.rotation), 0.01);
  // The same view as a loop query: no eligible candidate that recent.
  LoopDetector loops(&ShippedVocabulary(), LoopTestDetectorOptions(), frames.camera);
  for (int i = 0; i < 6; ++i) loops.AddKeyframe(static_cast<int64_t>(i) * 1000000000, frames.Render(truth[i]));
  EXPECT_FALSE(loops.AddKeyframe(6000000000, frames.Render(truth[6])).has_value());
  // A segment that begins at keyframe 0 has nothing to relocalize against.
  LoopDetector empty(&ShippedVocabulary(), LoopTestDetectorOptions(), frames.camera);
  EXPECT_FALSE(empty.AddRelocalizationKeyframe(0, frames.Render(truth[0]), 0).has_value());
}

// Keyframes on a circle (truth) and a drifting odometry chain of it.
struct LoopTestChain {
  std::vector<Rigid3d> truth, odometry;
};

LoopTestChain MakeLoopTestChain(int n, double yaw_drift, double scale_drift) {
  LoopTestChain c;
  for (int k = 0; k <= n; ++k) {
    const double a = 2 * M_PI * k / n;
    c.truth.emplace_back(Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())),
                         Eigen::Vector3d(2 * std::cos(a), 2 * std::sin(a), 0.1 * std::sin(3 * a)));
  }
  c.odometry.push_back(c.truth[0]);
  for (int k = 1; k <= n; ++k) {
    Rigid3d rel = c.truth[k - 1].Inverse() * c.truth[k];
    rel.translation *= 1.0 + scale_drift;
    rel.rotation = Eigen::AngleAxisd(yaw_drift, Eigen::Vector3d::UnitZ()) * rel.rotation;
    c.odometry.push_back(c.odometry.back() * rel);
  }
  return c;
}

double LoopTestMeanError(const std::vector<Rigid3d>& a, const std::vector<Rigid3d>& b) {
  double s = 0;
  for (size_t k = 0; k < a.size(); ++k) s += (a[k].translation - b[k].translation).norm();
  return s / a.size();
}

void ExpectPoseGraphCloses(const std::optional<Eigen::Vector3d>& gravity) {
  const int n = 40;
  const LoopTestChain c = MakeLoopTestChain(n, 0.004, 0.01);
  LoopConstraint loop;
  loop.query = n;
  loop.match = 0;
  loop.match_from_query = c.truth[0].Inverse() * c.truth[n];  // the same pose: identity
  PoseGraphOptions o;  // one loop edge as certain as an odometry edge
  o.odometry_sigma_m = o.loop_sigma_m = 0.01;
  o.odometry_sigma_rad = o.loop_sigma_rad = 0.005;
  auto r = OptimizePoseGraph(c.odometry, {loop}, gravity, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const double before = LoopTestMeanError(c.odometry, c.truth);
  const double after = LoopTestMeanError(r->world_from_keyframe, c.truth);
  EXPECT_GT(before, 0.1);
  EXPECT_LT(after, 0.2 * before) << "before " << before << " after " << after;
  // The loop's end meets its start.
  EXPECT_GT((c.odometry[n].translation - c.truth[n].translation).norm(), 0.2);
  EXPECT_LT((r->world_from_keyframe[n].translation - r->world_from_keyframe[0].translation).norm(), 0.01);
  EXPECT_EQ(r->world_from_keyframe[0].translation, c.odometry[0].translation);  // fixed
}

TEST(LoopPoseGraph, DriftingChainWithOneLoopEdge6Dof) { ExpectPoseGraphCloses(std::nullopt); }

TEST(LoopPoseGraph, DriftingChainWithOneLoopEdge4Dof) { ExpectPoseGraphCloses(Eigen::Vector3d(0, 0, -9.81)); }

// A tracking loss at keyframe 20: odometry carried the last pose over the gap, so the second
// segment is off by the motion during the loss (0.5 m, 20 deg). One relocalization edge (keyframe
// 20 against keyframe 17, true relative pose) with the segment's weak incoming edge puts the
// segment back; with that edge as stiff as odometry the error is shared along the whole chain.
TEST(LoopPoseGraph, RelocalizationPlacesTheSegmentAfterALoss) {
  const int n = 40, start = 20;
  LoopTestChain c = MakeLoopTestChain(n, 0.0, 0.0);
  const Rigid3d jump(Eigen::Quaterniond(Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(0.5, -0.2, 0));
  for (int k = start; k <= n; ++k) c.odometry[k] = c.odometry[start - 1] * jump.Inverse() * (c.truth[start - 1].Inverse() * c.truth[k]);
  LoopConstraint reloc;
  reloc.query = start;
  reloc.match = start - 3;
  reloc.match_from_query = c.truth[start - 3].Inverse() * c.truth[start];
  PoseGraphOptions o;
  auto placed = OptimizePoseGraph(c.odometry, {reloc}, std::nullopt, o, {static_cast<size_t>(start)});
  ASSERT_TRUE(placed.ok()) << placed.status().ToString();
  auto stiff = OptimizePoseGraph(c.odometry, {reloc}, std::nullopt, o);
  ASSERT_TRUE(stiff.ok()) << stiff.status().ToString();
  double placed_max = 0, stiff_max = 0;
  for (int k = 0; k <= n; ++k) {
    placed_max = std::max(placed_max, (placed->world_from_keyframe[k].translation - c.truth[k].translation).norm());
    stiff_max = std::max(stiff_max, (stiff->world_from_keyframe[k].translation - c.truth[k].translation).norm());
  }
  EXPECT_GT(LoopTestMeanError(c.odometry, c.truth), 0.3);
  EXPECT_LT(placed_max, 0.01) << "stiff " << stiff_max;
  EXPECT_GT(stiff_max, 0.1);
}

TEST(LoopPoseGraph, ConsistentEdgesLeaveTheChainUnchanged) {
  const LoopTestChain c = MakeLoopTestChain(20, 0.0, 0.0);
  LoopConstraint loop;
  loop.query = 15;
  loop.match = 3;
  loop.match_from_query = c.truth[3].Inverse() * c.truth[15];
  auto r = OptimizePoseGraph(c.truth, {loop}, std::nullopt, PoseGraphOptions{});
  ASSERT_TRUE(r.ok());
  for (size_t k = 0; k < c.truth.size(); ++k) {
    EXPECT_LT((r->world_from_keyframe[k].translation - c.truth[k].translation).norm(), 1e-9);
    EXPECT_LT(r->world_from_keyframe[k].rotation.angularDistance(c.truth[k].rotation), 1e-9);
  }
}

}  // namespace
}  // namespace semslam::vio
