// libs/objects' pieces against exact, constructed truth: box fitting, the association score
// S = M / N, the Hungarian assignment, the Bayes class update, the object map's merge / create /
// removal, and the Kalman box tracker's smoothing of a simulated noisy static box.
#include <array>
#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "semslam/objects/association.h"
#include "semslam/objects/box_fit.h"
#include "semslam/objects/map_objects.h"
#include "semslam/objects/object_map.h"
#include "semslam/objects/observation.h"
#include "semslam/objects/support.h"
#include "semslam/objects/tracker.h"

namespace semslam::objects {
namespace {

// Points on the surface grid of an oriented box (spacing `step`), every face.
std::vector<Eigen::Vector3f> BoxSurface(const OrientedBox3& b, double step) {
  std::vector<Eigen::Vector3f> pts;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d h = b.size / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      const int n1 = static_cast<int>(std::round(b.size[a1] / step)), n2 = static_cast<int>(std::round(b.size[a2] / step));
      for (int i = 0; i <= n1; ++i)
        for (int j = 0; j <= n2; ++j) {
          Eigen::Vector3d p;
          p[axis] = sign * h[axis];
          p[a1] = -h[a1] + b.size[a1] * i / n1;
          p[a2] = -h[a2] + b.size[a2] * j / n2;
          pts.push_back((b.center + R * p).cast<float>());
        }
    }
  return pts;
}

TEST(BoxFit, RecoversAnOrientedBoxFromItsSurface) {
  OrientedBox3 truth;
  truth.center = Eigen::Vector3d(1.0, -2.0, 0.4);
  truth.size = Eigen::Vector3d(1.2, 0.6, 0.8);
  truth.yaw = 0.5;
  const OrientedBox3 fit = FitGravityAlignedBox(BoxSurface(truth, 0.05));
  EXPECT_NEAR((fit.center - truth.center).norm(), 0, 1e-5);
  EXPECT_NEAR((fit.size - truth.size).norm(), 0, 1e-5);
  EXPECT_NEAR(BoxYawError(fit.yaw, truth.yaw), 0, 1e-6);
  EXPECT_GT(BoxIoU(fit, truth), 0.9999);
  // The longer side is the box's x axis whatever the points' order: a quarter turn gives the same box.
  truth.size = Eigen::Vector3d(0.6, 1.2, 0.8);
  const OrientedBox3 turned = FitGravityAlignedBox(BoxSurface(truth, 0.05));
  EXPECT_NEAR(turned.size.x(), 1.2, 1e-5);
  EXPECT_NEAR(BoxYawError(turned.yaw, 0.5 + M_PI / 2), 0, 1e-6);
  EXPECT_EQ(FitGravityAlignedBox({}).Volume(), 0);
}

TEST(BoxFit, FaceNormalVotesGiveAPartialFootprintItsDirection) {
  // Two faces of a 1.2 x 0.6 footprint at yaw 28.5 deg (a vote bin's centre) seen up to an
  // occluding diagonal: the hull is the right triangle of three corners, whose rectangle has the
  // same area along a leg as along the hypotenuse. The faces' normals vote for the yaw (mod 90 deg).
  const double yaw = 28.5 * M_PI / 180;
  const Eigen::Rotation2Dd r(yaw);
  std::vector<Eigen::Vector2d> xy;
  for (int i = 0; i <= 24; ++i) xy.push_back(r * Eigen::Vector2d(0.05 * i, 0));
  for (int i = 1; i <= 12; ++i) xy.push_back(r * Eigen::Vector2d(0, 0.05 * i));
  for (int i = 1; i < 12; ++i) xy.push_back(r * Eigen::Vector2d(1.2 - 0.1 * i, 0.05 * i));
  YawVotes faces;
  for (int i = 0; i < 30; ++i) faces.Add(yaw - M_PI / 2);  // the long face's outward normal
  for (int i = 0; i < 20; ++i) faces.Add(yaw + M_PI);      // the short face's
  ASSERT_TRUE(faces.Dominant().has_value());
  EXPECT_NEAR(*faces.Dominant(), yaw, 1e-9);
  const OrientedBox3 box = BoxFromFootprintHull(ConvexHull2d(xy), 0, 1, &faces);
  EXPECT_NEAR(BoxYawError(box.yaw, yaw), 0, 1e-9);
  EXPECT_NEAR(box.size.x(), 1.2, 1e-9);
  EXPECT_NEAR(box.size.y(), 0.6, 1e-9);
  EXPECT_NEAR((box.center.head<2>() - r * Eigen::Vector2d(0.6, 0.3)).norm(), 0, 1e-9);
  // Votes spread over every direction (a round object), or too few: the minimum-area rectangle,
  // 2 x 1 along the diameter of a half disc.
  YawVotes round, few;
  for (int i = 0; i < 900; ++i) round.Add(i * M_PI / 1800);
  for (int i = 0; i < 19; ++i) few.Add(yaw);
  EXPECT_FALSE(round.Dominant().has_value());
  EXPECT_FALSE(few.Dominant().has_value());
  std::vector<Eigen::Vector2d> half;
  for (int i = 0; i <= 90; ++i) half.push_back(r * Eigen::Vector2d(std::cos(M_PI * i / 90), std::sin(M_PI * i / 90)));
  const OrientedBox3 disc = BoxFromFootprintHull(ConvexHull2d(half), 0, 1, &round);
  EXPECT_NEAR(BoxYawError(disc.yaw, yaw), 0, 1e-9);
  EXPECT_NEAR(disc.size.x(), 2.0, 1e-9);
  EXPECT_NEAR(disc.size.y(), 1.0, 1e-3);
}

TEST(Observation, DepthNormalsOfAWallVoteForItsDirection) {
  // A camera at (0, 0, 1) looking along world +x sees a wall 2 m away whose normal is turned by
  // 0.3 rad about z: every pixel's normal is horizontal at 0.3 rad + a half turn.
  const Camera camera = Camera::Pinhole(64, 48, 50, 50, 31.5, 23.5);
  Eigen::Matrix3d rot;
  rot << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Rigid3d world_from_cam{Eigen::Quaterniond(rot), Eigen::Vector3d(0, 0, 1)};
  const double a = 0.3;
  const Eigen::Vector3d n(-std::cos(a), -std::sin(a), 0);  // faces the camera; n . p = -2
  std::vector<float> depth(64 * 48);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const Eigen::Vector3d ray = rot * Eigen::Vector3d((x - 31.5) / 50, (y - 23.5) / 50, 1);
      depth[y * 64 + x] = static_cast<float>((-2 - n.dot(world_from_cam.translation)) / n.dot(ray));
    }
  const LabelImage ones(64, 48, 1, 1);
  auto obs = ExtractObservations(depth.data(), ones, ones, nullptr, {}, camera, world_from_cam, {false, true},
                                 ObservationOptions{});
  ASSERT_TRUE(obs.ok()) << obs.status().ToString();
  ASSERT_EQ(obs->size(), 1u);
  const ObjectObservation& o = obs->front();
  EXPECT_GT(o.yaw_votes.total, 60.0 * 44);  // every pixel but the last row and column
  ASSERT_TRUE(o.yaw_votes.Dominant().has_value());
  EXPECT_NEAR(*o.yaw_votes.Dominant(), a, 0.5 * M_PI / 180);
  EXPECT_LT(BoxYawError(o.box.yaw, a + M_PI / 2), 0.5 * M_PI / 180);  // the wall's direction is the long side
}

TEST(BoxFit, HullAndHalfTurnWrap) {
  const auto hull = ConvexHull2d({{0, 0}, {2, 0}, {1, 1}, {2, 2}, {0, 2}, {1, 0}, {0.5, 0.5}});
  ASSERT_EQ(hull.size(), 4u);  // collinear (1, 0) and interior points dropped
  EXPECT_EQ(hull[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(hull[1], Eigen::Vector2d(2, 0));
  EXPECT_NEAR(WrapHalfTurn(M_PI), 0, 1e-12);
  EXPECT_NEAR(WrapHalfTurn(3 * M_PI / 4), -M_PI / 4, 1e-12);
  EXPECT_NEAR(WrapHalfTurn(-M_PI / 2), M_PI / 2, 1e-12);
}

TEST(Association, OverlapScoreIsTheShareOfPointsWithANeighbourInTheRadius) {
  // Map cloud: a 10 x 10 grid at 1 cm in z = 0. Observation: 40 points, 30 of them 1.5 cm above
  // grid points (within 2 cm) and 10 of them 3 cm above (beyond): S = 30 / 40 exactly.
  std::vector<Eigen::Vector3f> map;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) map.emplace_back(0.01f * i, 0.01f * j, 0.0f);
  std::vector<Eigen::Vector3f> obs;
  for (int k = 0; k < 40; ++k) obs.emplace_back(0.01f * (k % 10), 0.01f * (k / 10), k < 30 ? 0.015f : 0.03f);
  const PointIndex index(map);
  EXPECT_EQ(index.size(), 100u);
  EXPECT_DOUBLE_EQ(OverlapScore(index, obs, 0.02), 0.75);
  EXPECT_DOUBLE_EQ(OverlapScore(index, obs, 0.031), 1.0);
  EXPECT_DOUBLE_EQ(OverlapScore(index, obs, 0.01), 0.0);
  EXPECT_DOUBLE_EQ(OverlapScore(index, {}, 0.02), 0.0);
  EXPECT_DOUBLE_EQ(OverlapScore(PointIndex({}), obs, 0.02), 0.0);
  // Subsampled: at most 20 of the 40 points, every 2nd: 15 of 20 within 2 cm.
  EXPECT_DOUBLE_EQ(OverlapScore(index, obs, 0.02, 20), 0.75);
  EXPECT_DOUBLE_EQ(OverlapScore(index, obs, 0.02, 8), 6.0 / 8);  // every 5th: 0, 5, ..., 25 within, 30, 35 not
  // An index grown by Add answers for the added points too.
  PointIndex grown(std::vector<Eigen::Vector3f>{});
  grown.Add(map);
  EXPECT_DOUBLE_EQ(OverlapScore(grown, obs, 0.02), 0.75);
}

// Brute force of S's neighbour test: any map point within the closed ball (double distances).
bool AssociationBruteHasNeighbor(const std::vector<Eigen::Vector3f>& map, const Eigen::Vector3f& p, double radius) {
  for (const auto& q : map)
    if ((p.cast<double>() - q.cast<double>()).squaredNorm() <= radius * radius) return true;
  return false;
}

TEST(Association, GridIndexAnswersAsBruteForceOnRandomCloudsForAnyRadiusAndCell) {
  // Random clouds around the origin (negative coordinates, cells crossed on every axis), some
  // points exactly on cell boundaries, grown in three Add batches; queries inside and around.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.07f, 0.07f);
  std::vector<Eigen::Vector3f> map;
  for (int k = 0; k < 600; ++k) map.emplace_back(u(rng), u(rng), 0.3f * u(rng));
  for (int k = 0; k < 40; ++k) map.emplace_back(0.02f * (k % 7 - 3), 0.01f * (k % 5 - 2), 0.04f * (k % 3 - 1));
  std::vector<Eigen::Vector3f> queries;
  for (int k = 0; k < 1500; ++k) queries.emplace_back(1.4f * u(rng), 1.4f * u(rng), 0.5f * u(rng));
  for (int k = 0; k < 60; ++k) queries.emplace_back(0.02f * (k % 9 - 4), 0.02f * (k % 4 - 2), 0.0f);
  for (double cell : {0.02, 0.011, 0.05}) {
    PointIndex index(std::vector<Eigen::Vector3f>(map.begin(), map.begin() + 200), cell);
    index.Add(std::vector<Eigen::Vector3f>(map.begin() + 200, map.begin() + 500));
    index.Add(std::vector<Eigen::Vector3f>(map.begin() + 500, map.end()));
    ASSERT_EQ(index.size(), map.size());
    for (double radius : {0.0, 0.004, 0.02, 0.031, 0.06}) {
      size_t hits = 0, mismatches = 0;
      for (const auto& q : queries) {
        const bool truth = AssociationBruteHasNeighbor(map, q, radius);
        hits += truth;
        mismatches += index.HasNeighbor(q, radius) != truth;
      }
      EXPECT_EQ(mismatches, 0u) << "cell " << cell << " radius " << radius;
      if (radius >= 0.02 && radius < 0.05) {  // both answers occur
        EXPECT_GT(hits, 100u);
        EXPECT_LT(hits, queries.size());
      }
    }
    // A map point itself is its own neighbour at radius 0.
    EXPECT_TRUE(index.HasNeighbor(map[611], 0.0));
  }
}

TEST(Association, OverlapScoreStopBelowDecidesAsTheFullCount) {
  // Observations sharing 0-100 % of their points with the map: with stop_below, S is the full
  // count's whenever it reaches stop_below, and below stop_below otherwise.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 0.3f);
  std::vector<Eigen::Vector3f> map;
  for (int k = 0; k < 3000; ++k) map.emplace_back(u(rng), u(rng), 0.0f);
  const PointIndex index(map);
  for (int share = 0; share <= 10; ++share) {
    std::vector<Eigen::Vector3f> obs;
    for (int k = 0; k < 500; ++k) obs.emplace_back(u(rng), u(rng), k % 10 < share ? 0.001f : 0.2f);
    size_t m = 0;
    for (const auto& p : obs) m += AssociationBruteHasNeighbor(map, p, 0.02);
    const double truth = static_cast<double>(m) / static_cast<double>(obs.size());
    EXPECT_DOUBLE_EQ(OverlapScore(index, obs, 0.02), truth);
    for (double stop : {0.2, 0.5, 0.9}) {
      const double s = OverlapScore(index, obs, 0.02, 0, stop);
      if (truth >= stop) {
        EXPECT_DOUBLE_EQ(s, truth);
      } else {
        EXPECT_LT(s, stop);
        EXPECT_GE(s, truth);  // an upper bound
      }
    }
  }
}

TEST(ObjectMapVoxels, BlockSetAnswersAsASetOfVoxelKeys) {
  // Random voxels, negative coordinates and block boundaries included, inserted twice in a random
  // order: the first insert of a voxel is true, every other false, as std::set's; a copy and a
  // moved-to set answer the same.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int64_t> u(-9, 9);
  std::vector<std::array<int64_t, 3>> voxels;
  for (int k = 0; k < 3000; ++k) voxels.push_back({u(rng), u(rng), u(rng)});
  std::set<std::array<int64_t, 3>> truth;
  VoxelBlockSet set;
  size_t mismatches = 0;
  for (const auto& v : voxels) mismatches += set.Insert(v[0], v[1], v[2]) != truth.insert(v).second;
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(set.size(), truth.size());
  ASSERT_LT(truth.size(), voxels.size());  // repeats occurred
  VoxelBlockSet copy = set;
  const VoxelBlockSet moved = std::move(set);
  for (int64_t x = -10; x <= 10; ++x)
    for (int64_t y = -10; y <= 10; ++y)
      for (int64_t z = -10; z <= 10; ++z) {
        const bool in = truth.count({x, y, z}) > 0;
        mismatches += copy.Contains(x, y, z) != in;
        mismatches += moved.Contains(x, y, z) != in;
      }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_FALSE(copy.Insert(voxels[5][0], voxels[5][1], voxels[5][2]));
  EXPECT_TRUE(copy.Insert(1 << 19, -(1 << 19), 7));
  EXPECT_TRUE(copy.Contains(1 << 19, -(1 << 19), 7));
  EXPECT_FALSE(moved.Contains(1 << 19, -(1 << 19), 7));
  // The moved-from set is empty and usable; it shares nothing with the set it moved to.
  EXPECT_EQ(set.size(), 0u);  // NOLINT(bugprone-use-after-move): defined by VoxelBlockSet
  EXPECT_TRUE(set.Insert(voxels[5][0], voxels[5][1], voxels[5][2]));
  EXPECT_EQ(moved.size(), truth.size());
  VoxelBlockSet assigned;
  assigned = std::move(copy);
  EXPECT_TRUE(assigned.Contains(1 << 19, -(1 << 19), 7));
  EXPECT_FALSE(assigned.Insert(1 << 19, -(1 << 19), 7));  // through the moved cache
  EXPECT_EQ(copy.size(), 0u);  // NOLINT(bugprone-use-after-move)
}

TEST(Association, HungarianFindsTheOptimalAssignment) {
  // Classic 4 x 4 example: optimum 140 (rows -> 1, 0, 2, 3), greedy row-wise minima would give 150+.
  Eigen::MatrixXd c(4, 4);
  c << 82, 83, 69, 92, 77, 37, 49, 92, 11, 69, 5, 86, 8, 9, 98, 23;
  const std::vector<int> a = SolveAssignment(c);
  ASSERT_EQ(a.size(), 4u);
  double total = 0;
  for (int i = 0; i < 4; ++i) total += c(i, a[i]);
  EXPECT_EQ(total, 140);
  EXPECT_EQ(a, (std::vector<int>{2, 1, 0, 3}));
  // Rectangular, more rows than columns, and forbidden pairs.
  Eigen::MatrixXd r(3, 2);
  r << 1, 5, 2, 1e9, 0.5, 1e9;
  EXPECT_EQ(SolveAssignment(r, 1e9), (std::vector<int>{1, -1, 0}));
  Eigen::MatrixXd f(2, 2);
  f << 1e9, 1e9, 1e9, 3;
  EXPECT_EQ(SolveAssignment(f, 1e9), (std::vector<int>{-1, 1}));
}

TEST(ObjectMapLabels, RecursiveBayesMatchesTheClosedForm) {
  // 4 classes, uniform prior; observations of class 2 with score 0.8, then class 1 with 0.6.
  std::vector<double> lp(4, std::log(0.25));
  ObjectMap::BayesUpdate(&lp, 2, 0.8, 0.95);
  ObjectMap::BayesUpdate(&lp, 1, 0.6, 0.95);
  const double o8 = 0.2 / 3, o6 = 0.4 / 3;
  const double p[4] = {o8 * o6, o8 * 0.6, 0.8 * o6, o8 * o6};
  const double z = p[0] + p[1] + p[2] + p[3];
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(std::exp(lp[c]), p[c] / z, 1e-12) << c;
  // Scores are capped: a score of 1 leaves the other classes possible.
  ObjectMap::BayesUpdate(&lp, 0, 1.0, 0.95);
  EXPECT_GT(std::exp(lp[2]), 0);
}

ObjectObservation MakeObservation(const OrientedBox3& b, uint16_t label, double score = 0.9) {
  ObjectObservation o;
  o.label = label;
  o.score = score;
  o.points = BoxSurface(b, 0.02);
  o.box = FitGravityAlignedBox(o.points);
  return o;
}

TEST(ObjectMapUpdate, MergesRecreatesAndRemoves) {
  ObjectMapOptions options;
  options.voxel_size_m = 0.01;
  ObjectMap map(options, 6);
  OrientedBox3 a, b;
  a.center = Eigen::Vector3d(0, 0, 0.4), a.size = Eigen::Vector3d(0.5, 0.5, 0.8);
  b.center = Eigen::Vector3d(2, 0, 0.4), b.size = Eigen::Vector3d(1.0, 0.6, 0.8);
  bool b_in_view = true;
  const InViewTest in_view = [&](const MapObject& m) { return m.box.center.x() < 1 || b_in_view; };
  FrameAssociation f0 = map.Update(0, {MakeObservation(a, 5), MakeObservation(b, 4)}, in_view);
  EXPECT_EQ(f0.created, 2u);
  ASSERT_EQ(map.objects().size(), 2u);
  // Frame 1: both observed again, in the other order, b shifted by 1 cm: both merge by S = M / N.
  OrientedBox3 b1 = b;
  b1.center.x() += 0.01;
  FrameAssociation f1 = map.Update(1, {MakeObservation(b1, 4), MakeObservation(a, 5)}, in_view);
  EXPECT_EQ(f1.merged, 2u);
  EXPECT_EQ(f1.created, 0u);
  EXPECT_EQ(f1.object_ids, (std::vector<int64_t>{f0.object_ids[1], f0.object_ids[0]}));
  EXPECT_EQ(map.objects()[0].observations, 2);
  EXPECT_EQ(map.objects()[0].MostProbableClass(), 5);
  EXPECT_EQ(map.objects()[1].MostProbableClass(), 4);
  // b in view but not observed: its existence decays until it is removed; a keeps being observed.
  size_t frames_to_removal = 0;
  for (int frame = 2; frame < 40 && map.objects().size() == 2; ++frame, ++frames_to_removal)
    map.Update(frame, {MakeObservation(a, 5)}, in_view);
  ASSERT_EQ(map.objects().size(), 1u);
  EXPECT_EQ(map.objects()[0].id, f0.object_ids[0]);
  // From logit(0.7) + logit(0.7) = 1.69 by logit(0.4) = -0.405 per frame below logit(0.1) = -2.20: 10 frames.
  EXPECT_EQ(frames_to_removal, 10u);
  // An object out of view keeps its existence.
  b_in_view = false;
  map.Update(50, {MakeObservation(b, 4)}, in_view);
  for (int frame = 51; frame < 80; ++frame) map.Update(frame, {MakeObservation(a, 5)}, in_view);
  EXPECT_EQ(map.objects().size(), 2u);
}

// The dynamic test's free-space count: a 0.4 m square of points 2 m in front of the camera is
// confirmed by a depth of 2 m, seen through by a depth of 3 m (the object left), and neither by a
// depth of 1 m (hidden behind something nearer) or no depth.
TEST(ObjectMapDynamic, SeenThroughCountsConfirmedSeenThroughAndHiddenPoints) {
  const Camera camera = Camera::Pinhole(64, 48, 50, 50, 31.5, 23.5);
  const Rigid3d world_from_cam(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0));
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) points.emplace_back(1.0f - 0.2f + 0.02f * i, -0.2f + 0.02f * j, 2.0f);
  auto count = [&](float d) {
    const std::vector<float> depth(64 * 48, d);
    return CountSeenThrough(points, camera, world_from_cam, depth.data(), 64, 48);
  };
  const SeenThroughCount same = count(2.0f), farther = count(3.0f), nearer = count(1.0f), none = count(0.0f);
  EXPECT_EQ(same.tested, 200u);  // 400 points, every 2nd
  EXPECT_EQ(same.through, 0u);
  EXPECT_EQ(farther.tested, 200u);
  EXPECT_EQ(farther.through, 200u);
  EXPECT_EQ(nearer.tested, 0u);
  EXPECT_EQ(none.tested, 0u);
  // Within the margin (5 cm + 2 % of 2 m = 9 cm) the depth confirms the point.
  EXPECT_EQ(count(2.08f).through, 0u);
  EXPECT_EQ(count(2.10f).through, 200u);
  // Behind the camera: nothing.
  const Rigid3d turned(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())), Eigen::Vector3d(1, 0, 0));
  const std::vector<float> depth(64 * 48, 3.0f);
  EXPECT_EQ(CountSeenThrough(points, camera, turned, depth.data(), 64, 48).tested, 0u);
}

TEST(ObjectSupport, BottomReachesTheFloorOnlyThroughSpaceNeverObserved) {
  // A camera at (0, 0, 1) looking along world +x; a 0.4 m box centred 3 m ahead, 0.8-1.2 m high,
  // the floor at z = 0 (every bin below the box is in the image: 18 deg down, 25.6 deg half FOV).
  const Camera camera = Camera::Pinhole(64, 48, 50, 50, 31.5, 23.5);
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // columns: the camera's x, y, z axes in the world
  const Rigid3d world_from_cam{Eigen::Quaterniond(r), Eigen::Vector3d(0, 0, 1)};
  OrientedBox3 box;
  box.center = Eigen::Vector3d(3, 0, 1);
  box.size = Eigen::Vector3d::Constant(0.4);
  const std::vector<bool> is_support{false, true};  // class 1 is the support (floor)
  SupportOptions o;
  const auto evidence = [&](float d, uint16_t label, uint16_t instance, uint16_t own, int frames) {
    const std::vector<float> depth(64 * 48, d);
    const LabelImage labels(64, 48, 1, label), instances(64, 48, 1, instance);
    SupportEvidence e;
    for (int f = 0; f < frames; ++f)
      AddSupportEvidence(box, 0.0, camera, world_from_cam, depth.data(), labels, instances, is_support, own, o, &e);
    return e;
  };
  const auto bottom = [](const OrientedBox3& b) { return b.center.z() - b.size.z() / 2; };
  // Hidden behind a nearer surface (depth 2 m) in every frame: extended to the floor, top kept.
  const OrientedBox3 hidden = ExtendToSupport(box, 0.0, evidence(2.0f, 0, 0, 0, 3), o);
  EXPECT_NEAR(bottom(hidden), 0.0, 1e-12);
  EXPECT_NEAR(hidden.center.z() + hidden.size.z() / 2, 1.2, 1e-12);
  EXPECT_DOUBLE_EQ(hidden.center.x(), 3.0);
  // Seen through (depth 5 m): 16 bins (0.05-0.8 m) observed free; blocks from 2 frames on.
  const SupportEvidence free2 = evidence(5.0f, 0, 0, 0, 2);
  EXPECT_EQ(free2.observed_frames.size(), 16u);
  EXPECT_DOUBLE_EQ(bottom(ExtendToSupport(box, 0.0, free2, o)), 0.8);
  EXPECT_NEAR(bottom(ExtendToSupport(box, 0.0, evidence(5.0f, 0, 0, 0, 1), o)), 0.0, 1e-12);
  // A surface at the samples' depth (3 m, within 5 cm + 2 %): another thing there blocks; the
  // support class or the object's own instance does not.
  EXPECT_DOUBLE_EQ(bottom(ExtendToSupport(box, 0.0, evidence(3.0f, 0, 0, 0, 2), o)), 0.8);
  EXPECT_NEAR(bottom(ExtendToSupport(box, 0.0, evidence(3.0f, 1, 0, 0, 2), o)), 0.0, 1e-12);
  EXPECT_NEAR(bottom(ExtendToSupport(box, 0.0, evidence(3.0f, 0, 7, 7, 2), o)), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(bottom(ExtendToSupport(box, 0.0, evidence(3.0f, 0, 7, 5, 2), o)), 0.8);
  // A support above the bottom changes nothing.
  EXPECT_DOUBLE_EQ(bottom(ExtendToSupport(box, 0.9, SupportEvidence{}, o)), 0.8);
}

TEST(ObjectSupport, SupportIsTheHighestSurfaceBelowTheFootprint) {
  OrientedBox3 box;
  box.center = Eigen::Vector3d(0, 0, 1);
  box.size = Eigen::Vector3d(1.0, 0.4, 0.4);
  box.yaw = M_PI / 2;  // the footprint is 0.4 m along x, 1 m along y
  const std::vector<Eigen::Vector3f> below{{0.1f, 0.4f, 0.5f},   // inside, a top at 0.5 m
                                           {0.4f, 0.0f, 0.7f},   // outside the footprint (x > 0.2)
                                           {0.0f, 0.0f, 0.95f}};  // above the bottom + one bin
  SupportOptions o;
  EXPECT_NEAR(*SupportHeightBelow(box, {&below}, 0.0, o), 0.5, 1e-6);
  EXPECT_NEAR(*SupportHeightBelow(box, {}, 0.0, o), 0.0, 1e-12);
  EXPECT_FALSE(SupportHeightBelow(box, {}, std::nullopt, o).has_value());
  SupportHeight floor;
  for (double z : {0.003, 0.004, 0.006, 0.5, 0.5}) floor.Add(z);
  EXPECT_NEAR(*floor.Height(), 0.005, 1e-12);  // the mode's 1 cm bin centre
  EXPECT_FALSE(SupportHeight().Height().has_value());
}

TEST(BoxTracker, KalmanFilterHalvesTheJitterOfANoisyStaticBox) {
  OrientedBox3 truth;
  truth.center = Eigen::Vector3d(1, 2, 0.5), truth.size = Eigen::Vector3d(1.0, 0.5, 1.0), truth.yaw = 0.3;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  BoxTracker tracker(TrackerOptions{});
  double raw_sq = 0, filtered_sq = 0;
  int n = 0;
  const TrackInViewTest always = [](const OrientedBox3&) { return true; };
  for (int k = 0; k < 200; ++k) {
    TrackDetection d;
    d.box = truth;
    d.box.center += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    d.box.size += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    d.box.yaw += noise(rng);
    d.label = 5;
    const std::vector<int64_t> ids = tracker.Step(1.0 / 30, {d}, always);
    ASSERT_EQ(ids.size(), 1u);
    EXPECT_EQ(ids[0], 1) << "one track for the whole sequence, frame " << k;
    if (k < 20) continue;  // converged
    ASSERT_EQ(tracker.tracks().size(), 1u);
    raw_sq += (d.box.center - truth.center).squaredNorm();
    filtered_sq += (tracker.tracks()[0].Box().center - truth.center).squaredNorm();
    ++n;
  }
  const double raw = std::sqrt(raw_sq / n), filtered = std::sqrt(filtered_sq / n);
  EXPECT_LT(filtered, raw / 2) << "raw " << raw << " m, filtered " << filtered << " m";
  EXPECT_TRUE(tracker.tracks()[0].confirmed);
  // Not dynamic at map_objects' default threshold (5 cm noise per axis).
  EXPECT_LT(tracker.tracks()[0].max_displacement_m, MapObjectsOptions().dynamic_displacement_m);
}

TEST(BoxTracker, MovingBoxKeepsItsTrackAndDiesAfterMisses) {
  BoxTracker tracker(TrackerOptions{});
  OrientedBox3 b;
  b.size = Eigen::Vector3d(0.5, 0.5, 1.7);
  const TrackInViewTest always = [](const OrientedBox3&) { return true; };
  for (int k = 0; k < 60; ++k) {
    b.center = Eigen::Vector3d(0.02 * k, 0, 0.85);  // 0.6 m/s at 30 Hz
    EXPECT_EQ(tracker.Step(1.0 / 30, {{b, 14, 7}}, always), (std::vector<int64_t>{1}));
  }
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_NEAR(tracker.tracks()[0].x(7), 0.6, 0.05);  // the filtered velocity
  EXPECT_GT(tracker.tracks()[0].max_displacement_m, 1.0);
  for (int k = 0; k < 5; ++k) tracker.Step(1.0 / 30, {}, always);
  EXPECT_TRUE(tracker.tracks().empty());
  ASSERT_EQ(tracker.finished().size(), 1u);
  EXPECT_EQ(tracker.finished()[0].object_id, 7);
}

}  // namespace
}  // namespace semslam::objects
