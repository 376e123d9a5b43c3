// benchmarks/fuse_tsdf/render_mesh_png as docs/tools/fuse_tsdf.md ("Pictures of meshes") shows
// it: the up axis (auto from the floor class, or --up), the class legend with unknown in grey, and
// point clouds (vertex-only PLY) as splats. Issue 15 item 10.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "semslam/core/label_set.h"
#include "semslam/core/mesh.h"
#include "semslam/io/image_io.h"
#include "semslam/io/ply.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;

fs::path Renderer() { return semslam::testing::BinDir() / "render_mesh_png"; }

std::string ReadAll(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A grid of n x n quads spanning origin + [0,1] u + [0,1] v, one label, normal u x v.
void AddPatch(Mesh* m, const Eigen::Vector3f& origin, const Eigen::Vector3f& u, const Eigen::Vector3f& v,
              uint16_t label, int n = 6) {
  const auto base = static_cast<uint32_t>(m->vertices.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      m->vertices.push_back(origin + u * (static_cast<float>(i) / n) + v * (static_cast<float>(j) / n));
      m->labels.push_back(label);
    }
  const auto at = [&](int i, int j) { return base + static_cast<uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m->faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m->faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
}

// A room corner with z up (Replica's convention): a 4 x 3 m floor at z = 0, a wall at x = 0
// and an unlabelled wall at y = 3, 2.5 m high, normals towards the room. `rotate` maps it to
// another convention.
Mesh Room(const Eigen::Matrix3f& rotate = Eigen::Matrix3f::Identity()) {
  Mesh m;
  AddPatch(&m, {0, 0, 0}, {4, 0, 0}, {0, 3, 0}, indoor::kFloor);
  AddPatch(&m, {0, 0, 0}, {0, 3, 0}, {0, 0, 2.5f}, indoor::kWall);
  AddPatch(&m, {0, 3, 0}, {4, 0, 0}, {0, 0, 2.5f}, indoor::kUnknown);
  for (auto& v : m.vertices) v = rotate * v;
  return m;
}

struct Render {
  int rc = -1;
  std::string out;
  ColorImage image;
};

Render RunRenderer(const fs::path& mesh, const std::string& args) {
  Render r;
  const fs::path png = mesh.parent_path() / (mesh.stem().string() + "_" + std::to_string(std::hash<std::string>{}(args)) + ".png");
  const fs::path log = png.string() + ".log";
  r.rc = semslam::testing::RunCommand("'" + Renderer().string() + "' '" + mesh.string() + "' '" + png.string() +
                                      "' " + args + " > '" + log.string() + "' 2>&1");
  r.out = ReadAll(log);
  if (r.rc == 0) {
    auto img = io::ReadColorImage(png);
    if (img.ok()) r.image = std::move(*img);
  }
  return r;
}

// Pixels below the legend (y >= 100 of 150) and above it, for a colour test.
struct HalfCounts {
  int upper = 0, lower = 0;
};
template <typename Pred>
HalfCounts CountPixels(const ColorImage& img, Pred pred) {
  HalfCounts c;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      if (x < 110 && y < 90) continue;  // the legend box
      if (!pred(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2))) continue;
      (y < img.height() / 2 ? c.upper : c.lower)++;
    }
  return c;
}

bool FloorGreen(int r, int g, int b) { return g > r + 25 && g > b + 25; }

class RenderMeshPng : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(Renderer())) GTEST_SKIP() << Renderer() << " is not built (benchmarks off)";
  }
};

// render_mesh_png MESH OUT 200 150 --color_by label: the floor class decides the up axis, so the
// floor is in the lower half whichever axis is up; --up -z shows the z-up room from below.
TEST_F(RenderMeshPng, AutoUpPutsTheFloorBelowForZUpAndYDownMeshes) {
  const fs::path dir = semslam::testing::ScratchDir();
  ASSERT_TRUE(io::WritePly(dir / "zup.ply", Room()).ok());
  Eigen::Matrix3f to_ydown;  // (x, y, z) -> (x, -z, y): y down, as 7-Scenes' camera-convention world
  to_ydown << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  ASSERT_TRUE(io::WritePly(dir / "ydown.ply", Room(to_ydown)).ok());
  // The azimuth puts the camera on the room's open side (the walls are at x = 0 and at y = 3, z = 3).
  for (const auto& [name, axis, view] : {std::tuple<std::string, std::string, std::string>{"zup", "+z", "30 35"},
                                         {"ydown", "-y", "150 35"}}) {
    const Render r = RunRenderer(dir / (name + ".ply"), "200 150 " + view + " --color_by label");
    ASSERT_EQ(r.rc, 0) << r.out;
    EXPECT_NE(r.out.find("up: " + axis), std::string::npos) << name << ": " << r.out;
    const HalfCounts floor = CountPixels(r.image, FloorGreen);
    EXPECT_GT(floor.lower, 200) << name;
    EXPECT_GT(floor.lower, 4 * floor.upper) << name;
  }
  const Render below = RunRenderer(dir / "zup.ply", "200 150 30 35 --color_by label --up -z");
  ASSERT_EQ(below.rc, 0) << below.out;
  const HalfCounts floor = CountPixels(below.image, FloorGreen);
  EXPECT_GT(floor.upper, floor.lower);
  EXPECT_NE(RunRenderer(dir / "zup.ply", "200 150 --up w").rc, 0);
}

// The legend names the classes present (and only those); unknown is grey, not black.
TEST_F(RenderMeshPng, LegendListsTheClassesPresentAndUnknownIsGrey) {
  const fs::path dir = semslam::testing::ScratchDir();
  ASSERT_TRUE(io::WritePly(dir / "room.ply", Room()).ok());
  const Render r = RunRenderer(dir / "room.ply", "200 150 --color_by label");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("legend: unknown floor wall\n"), std::string::npos) << r.out;
  const HalfCounts grey = CountPixels(r.image, [](int red, int g, int b) {
    return red > 60 && red < 200 && std::abs(red - g) < 6 && std::abs(g - b) < 6;
  });
  EXPECT_GT(grey.upper + grey.lower, 200);
  const HalfCounts black = CountPixels(r.image, [](int red, int g, int b) { return red < 30 && g < 30 && b < 30; });
  EXPECT_EQ(black.upper + black.lower, 0);
  // The legend box holds the floor's swatch (indoor colour, unshaded).
  const auto floor = IndoorLabelSet().Color(indoor::kFloor);
  bool swatch = false;
  for (int y = 0; y < 80 && !swatch; ++y)
    for (int x = 0; x < 40 && !swatch; ++x)
      swatch = r.image.at(x, y, 0) == floor[0] && r.image.at(x, y, 1) == floor[1] && r.image.at(x, y, 2) == floor[2];
  EXPECT_TRUE(swatch);
}

// eval_completeness's coloured point PLYs (vertices and colours, no faces) are drawn as splats.
TEST_F(RenderMeshPng, PointCloudsAreDrawnAsSplats) {
  const fs::path dir = semslam::testing::ScratchDir();
  Mesh cloud = Room();
  cloud.faces.clear();
  cloud.colors.clear();
  for (uint16_t l : cloud.labels)
    cloud.colors.push_back(l == indoor::kFloor ? std::array<uint8_t, 3>{230, 20, 20} : std::array<uint8_t, 3>{20, 20, 230});
  cloud.labels.clear();
  ASSERT_TRUE(io::WritePly(dir / "cloud.ply", cloud).ok());
  const Render r = RunRenderer(dir / "cloud.ply", "200 150 --up z --point_size_px 3");
  ASSERT_EQ(r.rc, 0) << r.out;
  const HalfCounts red = CountPixels(r.image, [](int red, int g, int b) { return red > 200 && g < 60 && b < 60; });
  EXPECT_GT(red.lower, 50);
  EXPECT_GT(red.lower, red.upper);
}

// --voxel_m draws each point as a cube of that edge: a sparse cloud (every 4th point) covers more
// of the image as voxels than as 1-pixel splats, and in the points' own colour.
TEST_F(RenderMeshPng, VoxelCubesCoverMoreThanSplatsInThePointsColour) {
  const fs::path dir = semslam::testing::ScratchDir();
  const Mesh room = Room();
  Mesh cloud;
  for (size_t i = 0; i < room.vertices.size(); i += 4) {
    cloud.vertices.push_back(room.vertices[i]);
    cloud.colors.push_back({230, 20, 20});
  }
  ASSERT_TRUE(io::WritePly(dir / "sparse.ply", cloud).ok());
  const auto red = [](int r, int g, int b) { return r > 100 && g < 60 && b < 60; };
  const Render splats = RunRenderer(dir / "sparse.ply", "200 150 --up z --point_size_px 1");
  const Render cubes = RunRenderer(dir / "sparse.ply", "200 150 --up z --voxel_m 0.2");
  ASSERT_EQ(splats.rc, 0) << splats.out;
  ASSERT_EQ(cubes.rc, 0) << cubes.out;
  const HalfCounts s = CountPixels(splats.image, red), c = CountPixels(cubes.image, red);
  EXPECT_GT(c.lower + c.upper, 2 * (s.lower + s.upper));
  EXPECT_EQ(RunRenderer(dir / "sparse.ply", "200 150 --voxel_m -1").rc, 2);
}

// --boxes draws an object map's boxes over the mesh as rods in the class colour (the indoor set's
// chair colour here), where the mesh alone has none of it; a missing objects.json is an error.
TEST_F(RenderMeshPng, BoxesOfAnObjectMapAreDrawnInTheirClassColour) {
  const fs::path dir = semslam::testing::ScratchDir();
  ASSERT_TRUE(io::WritePly(dir / "room.ply", Room()).ok());
  std::ofstream(dir / "objects.json")
      << R"({"format": "semslam.objects", "version": 1, "frame": "world", "objects": [)"
      << R"({"class": "chair", "center": [2, 1.5, 0.5], "size": [1, 1, 1], "yaw": 0.3}]})";
  const auto chair = IndoorLabelSet().Color(IndoorLabelSet().FindByName("chair")->id);
  const auto near_chair = [&](int r, int g, int b) {
    return std::abs(r - chair[0]) < 40 && std::abs(g - chair[1]) < 40 && std::abs(b - chair[2]) < 40;
  };
  const Render plain = RunRenderer(dir / "room.ply", "200 150 30 35 --up z");
  const Render boxed = RunRenderer(dir / "room.ply", "200 150 30 35 --up z --boxes '" +
                                                         (dir / "objects.json").string() + "' --box_edge_m 0.08");
  ASSERT_EQ(plain.rc, 0) << plain.out;
  ASSERT_EQ(boxed.rc, 0) << boxed.out;
  EXPECT_NE(boxed.out.find("boxes: 1 from"), std::string::npos) << boxed.out;
  // Every pixel (no legend here: CountPixels leaves out the legend's corner, where the box is).
  const auto count = [&](const ColorImage& img) {
    int n = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) n += near_chair(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2));
    return n;
  };
  EXPECT_EQ(count(plain.image), 0);
  EXPECT_GT(count(boxed.image), 40);  // 12 rods of 2-3 px: 87 pixels within the colour band
  EXPECT_EQ(RunRenderer(dir / "room.ply", "200 150 --boxes '" + (dir / "none.json").string() + "'").rc, 2);
}

}  // namespace
}  // namespace semslam
