// ObjectMap::Update per keyframe with 50 furniture-sized objects in the map (surface clouds at the
// 5 mm default voxel, ~40k-90k points each) and 10 observations per keyframe (partial views: two
// faces of an object, 1 mm off), against the naive peer that, per object near an observation,
// rebuilds a static nanoflann kd-tree over the whole merged cloud and scores every point. Prints
// mean and median ms per keyframe, wall and thread CPU time, for both in the same run.
//   bench_object_map [keyframes=20]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>

#include <Eigen/Geometry>
#include <nanoflann.hpp>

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

double BenchCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double BenchMedian(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double BenchMean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

// The peer's index: a static nanoflann kd-tree over one cloud.
struct BenchCloud {
  const std::vector<Eigen::Vector3f>* points = nullptr;
  size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using BenchKdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, BenchCloud>, BenchCloud, 3, uint32_t>;

// S = M / N over every point of `obs` against a kd-tree built here over `cloud`.
double BenchPeerScore(const std::vector<Eigen::Vector3f>& cloud, const std::vector<Eigen::Vector3f>& obs,
                      double radius) {
  BenchCloud adaptor{&cloud};
  BenchKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  size_t m = 0;
  for (const auto& p : obs) {
    uint32_t idx = 0;
    float d2 = 0;
    nanoflann::KNNResultSet<float, uint32_t> result(1);
    result.init(&idx, &d2);
    tree.findNeighbors(result, p.data(), nanoflann::SearchParams());
    m += result.size() > 0 && static_cast<double>(d2) <= radius * radius;
  }
  return obs.empty() ? 0 : static_cast<double>(m) / static_cast<double>(obs.size());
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
  std::vector<double> ours_ms, peer_ms, ours_cpu, peer_cpu;
  size_t observations = 0, candidates = 0;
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
    double c_peer = BenchCpuMs();
    double sink = 0;
    for (const auto& o : obs)
      for (const auto& m : map.objects()) {
        if ((m.box.center - o.box.center).norm() > 0.5) continue;
        std::vector<Eigen::Vector3f> merged = m.points;
        merged.insert(merged.end(), o.points.begin(), o.points.end());
        sink += BenchPeerScore(merged, o.points, options.match_radius_m);
      }
    peer_ms.push_back(BenchMs(t_peer));
    peer_cpu.push_back(BenchCpuMs() - c_peer);
    auto t_ours = std::chrono::steady_clock::now();
    const double c_ours = BenchCpuMs();
    const FrameAssociation a = map.Update(f, obs, [](const MapObject&) { return false; });
    ours_ms.push_back(BenchMs(t_ours));
    ours_cpu.push_back(BenchCpuMs() - c_ours);
    candidates += a.candidates;
    if (a.merged != obs.size() || sink <= 0) {
      std::printf("unexpected: %zu of %zu merged\n", a.merged, obs.size());
      return 1;
    }
  }
  std::printf("%d keyframes, %zu observations (%.0f points each), %zu candidates scored\n", keyframes, observations,
              static_cast<double>(BenchFaces(boxes[0], 0.005, 2).size()), candidates);
  std::printf("ms per keyframe                          wall mean  wall median  CPU mean  CPU median\n");
  std::printf("ours: ObjectMap::Update (assoc + merge)  %9.2f  %11.2f  %8.2f  %10.2f\n", BenchMean(ours_ms),
              BenchMedian(ours_ms), BenchMean(ours_cpu), BenchMedian(ours_cpu));
  std::printf("peer: kd-tree rebuilt, scoring only      %9.2f  %11.2f  %8.2f  %10.2f\n", BenchMean(peer_ms),
              BenchMedian(peer_ms), BenchMean(peer_cpu), BenchMedian(peer_cpu));
  std::printf("ratio peer / ours (CPU medians): %.1f\n", BenchMedian(peer_cpu) / BenchMedian(ours_cpu));
  // Where a merge's time goes, on one object (88k points) and one observation, 10 times.
  {
    const MapObject& m = map.objects()[0];
    ObjectObservation o;
    OrientedBox3 b = boxes[0];
    b.center += Eigen::Vector3d(0.002, 0.001, 0);
    o.points = BenchFaces(b, 0.005, 2);
    double hash_ms = 0, add_ms = 0, hull_ms = 0, score_ms = 0;
    for (int r = 0; r < 10; ++r) {
      VoxelBlockSet voxels = m.voxels;
      PointIndex index(m.points, options.match_radius_m);
      auto t0 = std::chrono::steady_clock::now();
      std::vector<Eigen::Vector3f> fresh;
      for (const auto& p : o.points) {
        const int64_t kx = static_cast<int64_t>(std::floor(p.x() / 0.005));
        const int64_t ky = static_cast<int64_t>(std::floor(p.y() / 0.005));
        const int64_t kz = static_cast<int64_t>(std::floor(p.z() / 0.005));
        if (voxels.Insert(kx, ky, kz)) fresh.push_back(p);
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
    std::printf("  voxel-hash inserts %.2f ms, grid Add %.2f ms, hull %.2f ms, S (1000 points) %.2f ms\n",
                hash_ms / 10, add_ms / 10, hull_ms / 10, score_ms / 10);
  }
  return 0;
}
