// ObjectMap::Update per keyframe with 50 furniture-sized objects in the map (surface clouds at the
// 5 mm default voxel, ~40k-90k points each) and 10 observations per keyframe (partial views: two
// faces of an object, 1 mm off), against the peer that, per matched object, rebuilds a kd-tree
// over the whole merged cloud (what a static index needs). Prints ms per keyframe for both.
//   bench_object_map [keyframes=20]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <unordered_set>

#include <Eigen/Geometry>

#include "semslam/objects/association.h"
#include "semslam/objects/box_fit.h"
#include "semslam/objects/object_map.h"

namespace {

using semslam::OrientedBox3;
using namespace semslam::objects;

std::vector<Eigen::Vector3f> BenchFaces(const OrientedBox3& b, double step, int faces) {
  std::vector<Eigen::Vector3f> pts;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d h = b.size / 2;
  int face = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {1, -1}) {
      if (face++ >= faces) continue;
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      const int n1 = static_cast<int>(b.size[a1] / step), n2 = static_cast<int>(b.size[a2] / step);
      for (int i = 0; i <= n1; ++i)
        for (int j = 0; j <= n2; ++j) {
          Eigen::Vector3d p;
          p[axis] = sign * h[axis];
          p[a1] = -h[a1] + step * i;
          p[a2] = -h[a2] + step * j;
          pts.push_back((b.center + R * p).cast<float>());
        }
    }
  return pts;
}

double BenchMs(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int keyframes = argc > 1 ? std::atoi(argv[1]) : 20;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<OrientedBox3> boxes;
  for (int k = 0; k < 50; ++k) {  // a 10 x 5 grid, 1.5 m apart
    OrientedBox3 b;
    b.size = Eigen::Vector3d(0.4 + 0.6 * u(rng), 0.4 + 0.3 * u(rng), 0.5 + 0.5 * u(rng));
    b.center = Eigen::Vector3d(1.5 * (k % 10), 1.5 * (k / 10), b.size.z() / 2);
    b.yaw = u(rng) - 0.5;
    boxes.push_back(b);
  }
  ObjectMapOptions options;
  ObjectMap map(options, 20);
  std::vector<ObjectObservation> all;
  for (const auto& b : boxes) {
    ObjectObservation o;
    o.label = 5;
    o.points = BenchFaces(b, 0.005, 6);
    o.box = FitGravityAlignedBox(o.points);
    all.push_back(std::move(o));
  }
  map.Update(0, all, nullptr);
  size_t points = 0;
  for (const auto& m : map.objects()) points += m.points.size();
  std::printf("map: %zu objects, %zu points (%.0f per object)\n", map.objects().size(), points,
              static_cast<double>(points) / map.objects().size());
  double ours_ms = 0, peer_ms = 0;
  size_t observations = 0;
  for (int f = 1; f <= keyframes; ++f) {
    std::vector<ObjectObservation> obs;
    for (int k = 0; k < 10; ++k) {
      OrientedBox3 b = boxes[(f * 7 + k * 5) % 50];
      b.center += Eigen::Vector3d(0.001, -0.001, 0);
      ObjectObservation o;
      o.label = 5;
      o.score = 0.9;
      o.points = BenchFaces(b, 0.005, 2);
      o.box = FitGravityAlignedBox(o.points);
      obs.push_back(std::move(o));
    }
    observations += obs.size();
    // Peer: the scores against indices rebuilt from each matched object's merged cloud.
    auto t_peer = std::chrono::steady_clock::now();
    double sink = 0;
    for (const auto& o : obs)
      for (const auto& m : map.objects()) {
        if ((m.box.center - o.box.center).norm() > 0.5) continue;
        std::vector<Eigen::Vector3f> merged = m.points;
        merged.insert(merged.end(), o.points.begin(), o.points.end());
        const PointIndex rebuilt(std::move(merged));
        sink += OverlapScore(rebuilt, o.points, options.match_radius_m);
      }
    peer_ms += BenchMs(t_peer);
    auto t_ours = std::chrono::steady_clock::now();
    const FrameAssociation a = map.Update(f, obs, [](const MapObject&) { return false; });
    ours_ms += BenchMs(t_ours);
    if (a.merged != obs.size() || sink <= 0) {
      std::printf("unexpected: %zu of %zu merged\n", a.merged, obs.size());
      return 1;
    }
  }
  std::printf("%d keyframes, %zu observations (%.0f points each)\n", keyframes, observations,
              static_cast<double>(BenchFaces(boxes[0], 0.005, 2).size()));
  std::printf("ObjectMap::Update (dynamic kd-tree, association + merge + boxes): %.2f ms per keyframe\n",
              ours_ms / keyframes);
  std::printf("peer (static kd-tree rebuilt per matched object, scoring only):   %.2f ms per keyframe\n",
              peer_ms / keyframes);
  std::printf("ratio peer / ours: %.2f\n", peer_ms / ours_ms);
  // Where a merge's time goes, on one object (88k points) and one observation, 10 times.
  {
    const MapObject& m = map.objects()[0];
    ObjectObservation o;
    OrientedBox3 b = boxes[0];
    b.center += Eigen::Vector3d(0.002, 0.001, 0);
    o.points = BenchFaces(b, 0.005, 2);
    double hash_ms = 0, add_ms = 0, hull_ms = 0, score_ms = 0;
    for (int r = 0; r < 10; ++r) {
      std::unordered_set<int64_t> voxels = m.voxels;
      PointIndex index(m.points);
      auto t0 = std::chrono::steady_clock::now();
      std::vector<Eigen::Vector3f> fresh;
      for (const auto& p : o.points) {
        const int64_t kx = static_cast<int64_t>(std::floor(p.x() / 0.005)) + (1 << 20);
        const int64_t ky = static_cast<int64_t>(std::floor(p.y() / 0.005)) + (1 << 20);
        const int64_t kz = static_cast<int64_t>(std::floor(p.z() / 0.005)) + (1 << 20);
        if (voxels.insert((kx << 42) | (ky << 21) | kz).second) fresh.push_back(p);
      }
      hash_ms += BenchMs(t0);
      t0 = std::chrono::steady_clock::now();
      index.Add(fresh);
      add_ms += BenchMs(t0);
      t0 = std::chrono::steady_clock::now();
      std::vector<Eigen::Vector2d> xy = m.hull;
      for (const auto& p : fresh) xy.emplace_back(p.x(), p.y());
      const auto hull = ConvexHull2d(std::move(xy));
      hull_ms += BenchMs(t0);
      t0 = std::chrono::steady_clock::now();
      const double s = OverlapScore(index, o.points, 0.02, 1000);
      score_ms += BenchMs(t0);
      if (hull.empty() || s < 0) return 1;
      if (r == 0) std::printf("merge of %zu points, %zu in new voxels:\n", o.points.size(), fresh.size());
    }
    std::printf("  voxel-hash inserts %.2f ms, kd-tree Add %.2f ms, hull %.2f ms, S (1000 points) %.2f ms\n",
                hash_ms / 10, add_ms / 10, hull_ms / 10, score_ms / 10);
  }
  return 0;
}
