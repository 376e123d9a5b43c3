// bench_octree DATASET [frames] [stride] [max_range_m] [resolutions...]: whole-scan insertion of the
// dataset's first frames (GT poses, fuse_tsdf's depth filter) into liboctomap's OcTree
// (insertPointCloud, the same points, resolution and max range) and into SemanticOctree
// (compatible mode; fast mode on 1 and 2 threads), one after the other in this run. Prints per-frame
// medians, the ratio to insertPointCloud, tree memory and the fast mode's cell difference.
// `--table FILE` (anywhere in the arguments) also writes those rows as a result table (io/table.h;
// .json, .csv, .md or .tex by the extension), which scripts/reproduce.sh's 002 study reads.
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <string>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>
#include <octomap/OcTree.h>

#include "semslam/core/timer.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/table.h"
#include "semslam/mapping/semantic_octree.h"

namespace {

using semslam::mapping::OctreeCellKey;
using semslam::mapping::OctreeCellState;
using semslam::mapping::OctreeInsertMode;
using semslam::mapping::OctreeOptions;
using semslam::mapping::SemanticOctree;

struct BenchScan {
  std::vector<Eigen::Vector3f> points;
  Eigen::Vector3f origin;
};

double BenchMedian(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

uint64_t BenchPack(uint32_t x, uint32_t y, uint32_t z) {
  return static_cast<uint64_t>(x) | (static_cast<uint64_t>(y) << 16) | (static_cast<uint64_t>(z) << 32);
}

std::unordered_map<uint64_t, bool> BenchCells(const octomap::OcTree& tree) {
  std::unordered_map<uint64_t, bool> cells;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey b = it.getIndexKey();
    const int n = 1 << (tree.getTreeDepth() - it.getDepth());
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) cells[BenchPack(b[0] + x, b[1] + y, b[2] + z)] = tree.isNodeOccupied(*it);
  }
  return cells;
}

int BenchMain(int argc_in, char** argv_in) {
  std::vector<char*> args;
  std::string table_path;
  for (int i = 0; i < argc_in; ++i) {
    if (std::string(argv_in[i]) == "--table" && i + 1 < argc_in) {
      table_path = argv_in[++i];
      continue;
    }
    args.push_back(argv_in[i]);
  }
  const int argc = static_cast<int>(args.size());
  char** argv = args.data();
  semslam::io::ResultTable table({"resolution_m", "method", "frames", "points_per_frame", "ms_per_frame_median",
                                  "cpu_ms_per_frame_median", "memory_mb", "speedup_vs_octomap", "cells_differing",
                                  "cells_octomap"});
  table.title = "bench_octree: whole-scan insertion against liboctomap insertPointCloud (same run)";
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_octree DATASET [frames=5] [stride=20] [max_range_m=4] [resolutions=0.05 0.02] [--table FILE]\n");
    return 2;
  }
  const size_t frames = argc > 2 ? std::stoul(argv[2]) : 5, stride = argc > 3 ? std::stoul(argv[3]) : 20;
  const double max_range = argc > 4 ? std::stod(argv[4]) : 4.0;
  std::vector<double> resolutions;
  for (int i = 5; i < argc; ++i) resolutions.push_back(std::stod(argv[i]));
  if (resolutions.empty()) resolutions = {0.05, 0.02};
  auto source = semslam::datasets::OpenDataset(argv[1]);
  if (!source.ok()) {
    std::fprintf(stderr, "%s\n", source.status().ToString().c_str());
    return 2;
  }
  const auto& src = **source;
  const auto& gt = *src.ground_truth();
  for (double res : resolutions) {
    OctreeOptions o;
    o.resolution_m = res;
    o.max_range_m = max_range;
    semslam::mapping::SemanticOptions semantic;
    std::vector<BenchScan> scans;
    size_t points = 0;
    for (size_t i = 0; i < src.size() && scans.size() < frames; i += stride) {
      auto f = src.Read(i);
      const auto pose = f.ok() ? gt.FindExact(f->t_ns) : std::nullopt;
      if (!pose) continue;
      semslam::mapping::FrameInput in;
      in.depth = &f->depth;
      in.camera = f->camera;
      in.world_from_cam = gt.pose(*pose);
      auto scan = SemanticOctree(o, semantic).PointsOf(in);
      if (!scan.ok()) continue;
      scans.push_back({std::move(scan->points), scan->origin});
      points += scans.back().points.size();
    }
    fmt::print("{} frames of {} (stride {}), {} points/frame, resolution {} m, max range {} m\n", scans.size(), argv[1],
               stride, points / std::max<size_t>(1, scans.size()), res, max_range);
    octomap::OcTree ref(res);
    std::vector<double> ref_ms, ref_cpu;
    for (const BenchScan& s : scans) {
      octomap::Pointcloud cloud;
      for (const auto& p : s.points) cloud.push_back(p.x(), p.y(), p.z());
      semslam::Stopwatch w;
      const std::clock_t c0 = std::clock();
      ref.insertPointCloud(cloud, octomap::point3d(s.origin.x(), s.origin.y(), s.origin.z()), max_range);
      ref_cpu.push_back(1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      ref_ms.push_back(w.ElapsedMs());
    }
    const double ref_med = BenchMedian(ref_ms);
    const int64_t points_per_frame = static_cast<int64_t>(points / std::max<size_t>(1, scans.size()));
    (void)table.AddRow({res, std::string("octomap insertPointCloud"), static_cast<int64_t>(scans.size()), points_per_frame,
                        ref_med, BenchMedian(ref_cpu), ref.memoryUsage() / 1e6, 1.0, int64_t{0},
                        static_cast<int64_t>(BenchCells(ref).size())});
    fmt::print("  {:28s} {:9.1f} ms/frame (CPU {:8.1f} ms)  memory {:6.1f} MB\n", "octomap insertPointCloud", ref_med,
               BenchMedian(ref_cpu), ref.memoryUsage() / 1e6);
    struct Variant {
      const char* name;
      OctreeInsertMode mode;
      int threads;
    };
    for (const Variant& v : {Variant{"semslam compatible, 1 thread", OctreeInsertMode::kCompatible, 1},
                             Variant{"semslam fast, 1 thread", OctreeInsertMode::kFast, 1},
                             Variant{"semslam fast, 2 threads", OctreeInsertMode::kFast, 2}}) {
      o.mode = v.mode;
      o.num_threads = v.threads;
      SemanticOctree map(o, semantic);
      std::vector<double> ms, cpu;
      for (const BenchScan& s : scans) {
        semslam::Stopwatch w;
        const std::clock_t c0 = std::clock();
        map.InsertPoints(s.points, s.origin);
        cpu.push_back(1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
        ms.push_back(w.ElapsedMs());
      }
      map.Prune();  // OctoMap prunes during insertion; the lazy update prunes here
      const double med = BenchMedian(ms);
      std::unordered_map<uint64_t, bool> cells;
      map.ForEachKnownCell([&](const OctreeCellKey& k, OctreeCellState st) {
        cells[BenchPack(k.x, k.y, k.z)] = st == OctreeCellState::kOccupied;
      });
      const auto ref_cells = BenchCells(ref);
      size_t differ = 0;
      for (const auto& [k, occ] : ref_cells) {
        const auto it = cells.find(k);
        differ += (it == cells.end() || it->second != occ) ? 1 : 0;
      }
      for (const auto& [k, occ] : cells) differ += ref_cells.count(k) == 0 ? 1 : 0;
      fmt::print("  {:28s} {:9.1f} ms/frame (CPU {:8.1f} ms)  memory {:6.1f} MB  {:5.2f}x octomap  cells differing {} of {} "
                 "({:.2f} %)\n",
                 v.name, med, BenchMedian(cpu), map.MemoryBytes() / 1e6, ref_med / std::max(med, 1e-9), differ, ref_cells.size(),
                 100.0 * differ / std::max<size_t>(1, ref_cells.size()));
      (void)table.AddRow({res, std::string(v.name), static_cast<int64_t>(scans.size()), points_per_frame, med,
                          BenchMedian(cpu), map.MemoryBytes() / 1e6, ref_med / std::max(med, 1e-9),
                          static_cast<int64_t>(differ), static_cast<int64_t>(ref_cells.size())});
    }
  }
  if (!table_path.empty()) {
    const semslam::Status st = table.Write(table_path);
    if (!st.ok()) {
      std::fprintf(stderr, "bench_octree: %s\n", st.ToString().c_str());
      return 3;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return BenchMain(argc, argv); }
