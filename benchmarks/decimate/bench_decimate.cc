// bench_decimate MESH.ply [fraction=0.1] [reps=3]: mapping::DecimateMesh (label-preserving
// quadric decimation, OpenMesh) against Open3D 0.16's SimplifyQuadricDecimation, both to
// fraction x the input's triangles, on the same mesh, one after the other in this run. Prints per
// method the median wall and CPU seconds of `reps` runs, the faces left, the faces whose three
// vertices do not share one label (the input's count beside), and the symmetric surface distance
// to the input (input vertices to the output surface and output vertices to the input surface:
// mean and max, exact point-to-triangle distances, eval::SurfaceDistance).
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <open3d/geometry/TriangleMesh.h>

#include "semslam/core/timer.h"
#include "semslam/eval/reconstruction_distance.h"
#include "semslam/io/ply.h"
#include "semslam/mapping/decimate.h"

namespace {

using semslam::Mesh;

double DecMedian(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

size_t MixedLabelFaces(const Mesh& m) {
  if (m.labels.empty()) return 0;
  size_t mixed = 0;
  for (const auto& f : m.faces) mixed += (m.labels[f[0]] != m.labels[f[1]] || m.labels[f[0]] != m.labels[f[2]]) ? 1 : 0;
  return mixed;
}

struct DecDistance {
  double mean = 0, max = 0;
};

// Vertices of `from` to the surface of `to`.
DecDistance DecOneWay(const Mesh& from, const Mesh& to) {
  auto index = semslam::eval::SurfaceDistance::Build(to, semslam::eval::SurfaceKind::kMesh);
  if (!index.ok()) return {};
  const auto q = (*index)->Query(from.vertices);
  DecDistance d;
  for (float x : q.distances) {
    d.mean += x;
    d.max = std::max<double>(d.max, x);
  }
  d.mean /= std::max<size_t>(1, q.distances.size());
  return d;
}

Mesh FromOpen3d(const open3d::geometry::TriangleMesh& m) {
  Mesh out;
  for (const auto& v : m.vertices_) out.vertices.push_back(v.cast<float>());
  for (const auto& t : m.triangles_)
    out.faces.push_back({static_cast<uint32_t>(t.x()), static_cast<uint32_t>(t.y()), static_cast<uint32_t>(t.z())});
  return out;
}

void DecReport(const char* name, const std::vector<double>& wall, const std::vector<double>& cpu, const Mesh& input,
               const Mesh& output, bool labels) {
  const DecDistance a = DecOneWay(input, output), b = DecOneWay(output, input);
  fmt::print("  {:34s} {:8.2f} s wall (CPU {:8.2f} s)  faces {:9d}  mixed-label faces {}  distance in->out mean {:.4f} max "
             "{:.4f} m, out->in mean {:.4f} max {:.4f} m\n",
             name, DecMedian(wall), DecMedian(cpu), output.faces.size(),
             labels ? std::to_string(MixedLabelFaces(output)) : std::string("n/a (no labels)"), a.mean, a.max, b.mean,
             b.max);
}

int DecMain(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_decimate MESH.ply [fraction=0.1] [reps=3]\n");
    return 2;
  }
  const double fraction = argc > 2 ? std::stod(argv[2]) : 0.1;
  const int reps = argc > 3 ? std::stoi(argv[3]) : 3;
  auto mesh = semslam::io::ReadPly(argv[1]);
  if (!mesh.ok() || mesh->faces.empty()) {
    std::fprintf(stderr, "bench_decimate: %s: %s\n", argv[1], mesh.ok() ? "no faces" : mesh.status().ToString().c_str());
    return 2;
  }
  const size_t target = static_cast<size_t>(fraction * static_cast<double>(mesh->faces.size()));
  fmt::print("{}: {} vertices, {} faces ({} mixed-label), target {} faces ({:.0f} %), {} runs each\n", argv[1],
             mesh->vertices.size(), mesh->faces.size(), MixedLabelFaces(*mesh), target, 100 * fraction, reps);
  open3d::geometry::TriangleMesh o3d;
  for (const auto& v : mesh->vertices) o3d.vertices_.push_back(v.cast<double>());
  for (const auto& f : mesh->faces) o3d.triangles_.emplace_back(f[0], f[1], f[2]);
  if (!mesh->colors.empty())
    for (const auto& c : mesh->colors) o3d.vertex_colors_.emplace_back(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
  std::vector<double> ow, oc, sw, sc;
  Mesh ours, peer;
  for (int r = 0; r < reps; ++r) {
    semslam::Stopwatch w;
    std::clock_t c0 = std::clock();
    // Open3D's Python defaults: no error limit, boundary weight 1.
    const auto simplified = o3d.SimplifyQuadricDecimation(static_cast<int>(target), std::numeric_limits<double>::infinity(), 1.0);
    oc.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    ow.push_back(w.ElapsedSeconds());
    peer = FromOpen3d(*simplified);
    semslam::mapping::DecimateOptions d;
    d.target_faces = target;
    semslam::Stopwatch w2;
    c0 = std::clock();
    auto result = semslam::mapping::DecimateMesh(*mesh, d);
    sc.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    sw.push_back(w2.ElapsedSeconds());
    if (!result.ok()) {
      std::fprintf(stderr, "bench_decimate: %s\n", result.status().ToString().c_str());
      return 1;
    }
    ours = std::move(*result);
  }
  DecReport("Open3D SimplifyQuadricDecimation", ow, oc, *mesh, peer, false);
  DecReport("semslam DecimateMesh (labels kept)", sw, sc, *mesh, ours, !mesh->labels.empty());
  fmt::print("  time ratio Open3D / semslam: {:.2f} (wall), {:.2f} (CPU)\n", DecMedian(ow) / DecMedian(sw),
             DecMedian(oc) / DecMedian(sc));
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return DecMain(argc, argv); }
