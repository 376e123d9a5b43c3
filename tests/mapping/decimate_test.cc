// Label-preserving decimation (mapping::DecimateMesh) on constructed two-class meshes: a bumpy
// torus whose two halves are classes 1 and 2 (closed surface: no border), decimated to 10 %.
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include "semslam/eval/reconstruction_distance.h"
#include "semslam/eval/reconstruction_sampling.h"
#include "semslam/mapping/decimate.h"

namespace semslam::mapping {
namespace {

constexpr int kNu = 120, kNv = 48;  // 11520 faces
constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3f TorusPoint(int iu, int iv) {
  const double u = 2.0 * kPi * iu / kNu, v = 2.0 * kPi * iv / kNv;
  const double r = 0.2 + 0.02 * std::sin(3.0 * u) * std::cos(2.0 * v);  // bumps for the quadrics
  return Eigen::Vector3f(static_cast<float>((0.5 + r * std::cos(v)) * std::cos(u)),
                         static_cast<float>((0.5 + r * std::cos(v)) * std::sin(u)),
                         static_cast<float>(r * std::sin(v)));
}

// Class 1 for iu in [0, kNu/2], class 2 for iu in [kNu/2, kNu]. With `split`, the two boundary
// rings (iu = 0 and kNu/2) are duplicated, one copy per class, so no face mixes classes; without,
// the rings are shared (class 1) and the faces next to them mix classes, as mesher output does.
Mesh TwoClassTorus(bool split) {
  Mesh m;
  std::map<std::pair<int, int>, uint32_t> index;  // (iu, class) -> vertex
  auto vertex = [&](int iu, int iv, int face_class) {
    const int wrapped_u = iu % kNu, wrapped_v = iv % kNv;
    const bool on_ring = wrapped_u == 0 || wrapped_u == kNu / 2;
    const int cls = on_ring ? (split ? face_class : 1) : (wrapped_u < kNu / 2 ? 1 : 2);
    const auto key = std::make_pair(wrapped_u * kNv + wrapped_v, cls);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const uint32_t id = static_cast<uint32_t>(m.vertices.size());
    index[key] = id;
    m.vertices.push_back(TorusPoint(wrapped_u, wrapped_v));
    m.colors.push_back({static_cast<uint8_t>(wrapped_u * 2), static_cast<uint8_t>(wrapped_v * 5), 7});
    m.labels.push_back(static_cast<uint16_t>(cls));
    m.instances.push_back(static_cast<uint32_t>(cls * 10));
    m.confidences.push_back(0.25f + 0.001f * static_cast<float>(id % 500));
    return id;
  };
  for (int iu = 0; iu < kNu; ++iu)
    for (int iv = 0; iv < kNv; ++iv) {
      const int cls = iu < kNu / 2 ? 1 : 2;
      const uint32_t a = vertex(iu, iv, cls), b = vertex(iu + 1, iv, cls), c = vertex(iu + 1, iv + 1, cls),
                     d = vertex(iu, iv + 1, cls);
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  return m;
}

using PointKey = std::tuple<float, float, float>;
PointKey Key(const Eigen::Vector3f& p) { return {p.x(), p.y(), p.z()}; }

bool MixesLabels(const Mesh& m, const std::array<uint32_t, 3>& t) {
  return m.labels[t[0]] != m.labels[t[1]] || m.labels[t[0]] != m.labels[t[2]];
}

// Faces that mix labels, as sets of vertex positions (order-free).
std::set<std::set<PointKey>> MixedFaces(const Mesh& m) {
  std::set<std::set<PointKey>> out;
  for (const auto& t : m.faces)
    if (MixesLabels(m, t)) out.insert({Key(m.vertices[t[0]]), Key(m.vertices[t[1]]), Key(m.vertices[t[2]])});
  return out;
}

// Mean and largest distance of surface samples of `from` to the surface `to`.
std::pair<double, double> OneSidedDistance(const Mesh& from, const Mesh& to) {
  eval::SurfaceSamplingOptions sampling;
  sampling.density_per_m2 = 3000.0;
  auto samples = eval::SampleMeshSurface(from, sampling);
  EXPECT_TRUE(samples.ok());
  auto target = eval::SurfaceDistance::Build(to, eval::SurfaceKind::kMesh);
  EXPECT_TRUE(target.ok());
  const auto query = (*target)->Query(samples->vertices);
  double sum = 0.0, worst = 0.0;
  for (const float d : query.distances) {
    sum += d;
    worst = std::max(worst, static_cast<double>(d));
  }
  return {sum / static_cast<double>(query.distances.size()), worst};
}

double MeanEdgeLength(const Mesh& m) {
  double sum = 0.0;
  for (const auto& t : m.faces)
    for (int k = 0; k < 3; ++k) sum += (m.vertices[t[k]] - m.vertices[t[(k + 1) % 3]]).norm();
  return sum / (3.0 * static_cast<double>(m.num_faces()));
}

TEST(Decimate, TenPercentKeepsTheLabelBoundaryAndTheSurface) {
  const Mesh input = TwoClassTorus(/*split=*/false);
  ASSERT_TRUE(input.Validate().ok());
  DecimateOptions options;
  options.target_faces = input.num_faces() / 10;
  DecimateSummary summary;
  auto out = DecimateMesh(input, options, &summary);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  ASSERT_TRUE(out->Validate().ok());
  EXPECT_LE(out->num_faces(), options.target_faces);
  EXPECT_GT(out->num_faces(), options.target_faces * 9 / 10);
  EXPECT_EQ(summary.output_faces, out->num_faces());
  EXPECT_EQ(summary.locked_vertices, 4u * kNv);  // each boundary: the class-1 ring and the class-2 ring beside it
  // The faces mixing labels are exactly the input's (the boundary strip, vertex for vertex).
  EXPECT_EQ(MixedFaces(*out), MixedFaces(input));
  // Symmetric surface distance, against half the input's edge length (the "voxel" of this mesh).
  const double half_edge = 0.5 * MeanEdgeLength(input);
  const auto [mean_oi, max_oi] = OneSidedDistance(*out, input);
  const auto [mean_io, max_io] = OneSidedDistance(input, *out);
  // The criterion (under half a voxel) on the largest sample distance of either side.
  EXPECT_LT(std::max(max_oi, max_io), half_edge) << max_oi << " " << max_io;
  EXPECT_LE(std::max(mean_oi, mean_io), std::max(max_oi, max_io));
  std::printf("decimate 10%%: %zu -> %zu faces, symmetric distance mean %.4f / %.4f m, max %.4f / %.4f m, "
              "half edge %.4f m\n", input.num_faces(), out->num_faces(), mean_oi, mean_io, max_oi, max_io, half_edge);
}

TEST(Decimate, SplitBoundaryGivesNoMixedFaceAndKeepsAttributes) {
  const Mesh input = TwoClassTorus(/*split=*/true);
  ASSERT_TRUE(MixedFaces(input).empty());
  DecimateOptions options;
  options.target_faces = input.num_faces() / 10;
  auto out = DecimateMesh(input, options);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_LE(out->num_faces(), options.target_faces);
  EXPECT_TRUE(MixedFaces(*out).empty());
  // Every output vertex is an input vertex with all its attributes.
  std::map<std::pair<PointKey, uint16_t>, uint32_t> by_key;
  for (uint32_t v = 0; v < input.num_vertices(); ++v) by_key[{Key(input.vertices[v]), input.labels[v]}] = v;
  ASSERT_EQ(out->colors.size(), out->num_vertices());
  ASSERT_EQ(out->confidences.size(), out->num_vertices());
  ASSERT_EQ(out->instances.size(), out->num_vertices());
  size_t ring_vertices = 0;
  for (uint32_t v = 0; v < out->num_vertices(); ++v) {
    const auto it = by_key.find({Key(out->vertices[v]), out->labels[v]});
    ASSERT_NE(it, by_key.end());
    EXPECT_EQ(out->colors[v], input.colors[it->second]);
    EXPECT_EQ(out->confidences[v], input.confidences[it->second]);
    EXPECT_EQ(out->instances[v], input.instances[it->second]);
    const Eigen::Vector3f p = out->vertices[v];
    for (int iv = 0; iv < kNv; ++iv)
      if (p == TorusPoint(0, iv) || p == TorusPoint(kNu / 2, iv)) ++ring_vertices;
  }
  // Each boundary ring survives in both classes' copies (2 rings x 2 copies).
  EXPECT_EQ(ring_vertices, 4u * kNv);
}

// A checkerboard of labels (class by the parity of iu + iv) locks every vertex, so the
// label rule leaves the mesh as it is; without the rule (view_scene's moving-camera stand-in) the
// budget is reached, and every surviving vertex still has its own input attributes.
TEST(Decimate, WithoutTheLabelRuleACheckerboardReachesTheBudget) {
  Mesh input = TwoClassTorus(/*split=*/false);
  std::map<PointKey, uint16_t> checker;
  for (int iu = 0; iu < kNu; ++iu)
    for (int iv = 0; iv < kNv; ++iv) checker[Key(TorusPoint(iu, iv))] = static_cast<uint16_t>(1 + (iu + iv) % 2);
  for (uint32_t v = 0; v < input.num_vertices(); ++v) input.labels[v] = checker.at(Key(input.vertices[v]));
  DecimateOptions options;
  options.target_faces = input.num_faces() / 10;
  DecimateSummary kept_summary;
  auto kept = DecimateMesh(input, options, &kept_summary);
  ASSERT_TRUE(kept.ok()) << kept.status().ToString();
  EXPECT_EQ(kept->num_faces(), input.num_faces());
  EXPECT_EQ(kept_summary.locked_vertices, input.num_vertices());
  options.keep_label_boundaries = false;
  DecimateSummary free_summary;
  auto coarse = DecimateMesh(input, options, &free_summary);
  ASSERT_TRUE(coarse.ok()) << coarse.status().ToString();
  ASSERT_TRUE(coarse->Validate().ok());
  EXPECT_LE(coarse->num_faces(), options.target_faces);
  EXPECT_GT(coarse->num_faces(), options.target_faces * 9 / 10);
  EXPECT_EQ(free_summary.locked_vertices, 0u);  // a closed torus: no border either
  std::map<PointKey, uint32_t> by_position;
  for (uint32_t v = 0; v < input.num_vertices(); ++v) by_position[Key(input.vertices[v])] = v;
  for (uint32_t v = 0; v < coarse->num_vertices(); ++v) {
    const auto it = by_position.find(Key(coarse->vertices[v]));
    ASSERT_NE(it, by_position.end());
    EXPECT_EQ(coarse->labels[v], input.labels[it->second]);
    EXPECT_EQ(coarse->colors[v], input.colors[it->second]);
  }
}

// keep_mesh_border off: border vertices collapse only along straight stretches of the border, so
// a flat square keeps its four corners and its area exactly while its border thins out.
TEST(Decimate, AFreeBorderThinsOutAlongStraightEdgesAndKeepsCorners) {
  constexpr int n = 40;
  Mesh square;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      square.vertices.emplace_back(static_cast<float>(i) / n, static_cast<float>(j) / n, 0.0f);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      square.faces.push_back({a, b, c});
      square.faces.push_back({a, c, d});
    }
  const auto area = [](const Mesh& m) {
    double sum = 0.0;
    for (const auto& t : m.faces)
      sum += 0.5 * (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm();
    return sum;
  };
  DecimateOptions options;
  options.target_faces = 100;
  auto locked = DecimateMesh(square, options);
  ASSERT_TRUE(locked.ok());
  EXPECT_GT(locked->num_faces(), 4u * n);  // 160 border vertices kept: more than 100 faces remain
  options.keep_mesh_border = false;
  DecimateSummary summary;
  auto out = DecimateMesh(square, options, &summary);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(summary.locked_vertices, 0u);
  EXPECT_LE(out->num_faces(), 100u);
  EXPECT_NEAR(area(*out), 1.0, 1e-5);
  std::set<PointKey> kept;
  for (const auto& p : out->vertices) kept.insert(Key(p));
  for (const auto& corner : {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, 1, 0),
                             Eigen::Vector3f(1, 1, 0)})
    EXPECT_TRUE(kept.count(Key(corner))) << corner.transpose();
  options.max_border_turn_deg = -1.0;
  EXPECT_FALSE(DecimateMesh(square, options).ok());
}

TEST(Decimate, SmallComponentsAreRemoved) {
  Mesh input = TwoClassTorus(false);
  const uint32_t base = static_cast<uint32_t>(input.num_vertices());
  for (int k = 0; k < 4; ++k) {
    input.vertices.push_back(Eigen::Vector3f(2.0f + 0.01f * (k & 1), 0.01f * (k >> 1), 0.0f));
    input.colors.push_back({0, 0, 0});
    input.labels.push_back(3);
    input.instances.push_back(0);
    input.confidences.push_back(1.0f);
  }
  input.faces.push_back({base, base + 1, base + 3});
  input.faces.push_back({base, base + 3, base + 2});
  DecimateOptions options;
  options.min_component_faces = 10;
  DecimateSummary summary;
  auto out = DecimateMesh(input, options, &summary);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(summary.removed_components, 1u);
  EXPECT_EQ(summary.removed_component_faces, 2u);
  EXPECT_EQ(out->num_faces(), input.num_faces() - 2);  // no budget: nothing else changes
  EXPECT_EQ(out->num_vertices(), input.num_vertices() - 4);
  EXPECT_EQ(std::count(out->labels.begin(), out->labels.end(), 3), 0);
}

TEST(Decimate, BadOptionsAndMeshesAreErrors) {
  DecimateOptions options;
  options.max_normal_deviation_deg = 0.0;
  EXPECT_FALSE(options.Check().ok());
  options = {};
  options.max_error_m = -1.0;
  EXPECT_FALSE(DecimateMesh(TwoClassTorus(false), options).ok());
  Mesh bad = TwoClassTorus(false);
  bad.faces.push_back({0, 1, static_cast<uint32_t>(bad.num_vertices())});
  const auto result = DecimateMesh(bad, DecimateOptions{});
  ASSERT_FALSE(result.ok());
}

}  // namespace
}  // namespace semslam::mapping
