// SemanticOctree (semslam::occupancy) against liboctomap's insertPointCloud on the analytic scene
// (analytic_scene.h: exact depth, labels and colour at 160x120), and its outputs read back.
#include <cmath>
#include <map>
#include <memory>
#include <sstream>
#include <unordered_map>

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include "analytic_scene.h"
#include "octree_cells.h"
#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/mapping/semantic_octree.h"
#include "test_paths.h"

namespace semslam::mapping {
namespace {

// The same scans into liboctomap's OcTree with the same sensor model.
std::unique_ptr<octomap::OcTree> OctomapReference(const OctreeOptions& o, const std::vector<RenderedFrame>& frames,
                                                  const SemanticOctree& points_from) {
  auto tree = std::make_unique<octomap::OcTree>(o.resolution_m);
  tree->setProbHit(o.prob_hit);
  tree->setProbMiss(o.prob_miss);
  tree->setClampingThresMin(o.clamping_min);
  tree->setClampingThresMax(o.clamping_max);
  tree->setOccupancyThres(o.occupancy_threshold);
  for (const RenderedFrame& f : frames) {
    const auto scan = points_from.PointsOf(InputOf(f));
    EXPECT_TRUE(scan.ok());
    octomap::Pointcloud cloud;
    for (const Eigen::Vector3f& p : scan->points) cloud.push_back(p.x(), p.y(), p.z());
    tree->insertPointCloud(cloud, octomap::point3d(scan->origin.x(), scan->origin.y(), scan->origin.z()),
                           o.max_range_m);
  }
  return tree;
}

std::vector<RenderedFrame> Frames() {
  std::vector<RenderedFrame> frames;
  for (const Rigid3d& pose : ViewPoses()) frames.push_back(Render(Scene{}, pose));
  return frames;
}

SemanticOptions Semantic() {
  SemanticOptions s;
  s.num_classes = static_cast<int>(IndoorLabelSet().size());
  return s;
}

TEST(SemanticOctree, CompatibleModeEqualsOctomapInsertPointCloud) {
  const auto frames = Frames();
  for (double max_range : {-1.0, 2.0}) {
    OctreeOptions o;
    o.resolution_m = 0.05;
    o.max_range_m = max_range;
    o.mode = OctreeInsertMode::kCompatible;
    SemanticOctree map(o, Semantic());
    for (size_t i = 0; i < frames.size(); ++i) {
      ASSERT_TRUE(map.Insert(InputOf(frames[i], true)).ok());
      if (i % 2 == 1) map.Prune();  // later frames update (and expand) pruned leaves
    }
    const auto reference = OctomapReference(o, frames, map);
    const CellDifference d = Compare(KnownCells(map), KnownCells(*reference));
    EXPECT_GT(d.known_a, 10000u);
    EXPECT_EQ(d.only_a, 0u) << "max range " << max_range;
    EXPECT_EQ(d.only_b, 0u) << "max range " << max_range;
    EXPECT_EQ(d.state_differs, 0u) << "max range " << max_range;
  }
}

TEST(SemanticOctree, FastModeDiffersFromOctomapInFewCells) {
  const auto frames = Frames();
  OctreeOptions o;
  o.resolution_m = 0.05;
  SemanticOctree fast(o, Semantic());
  for (const RenderedFrame& f : frames) ASSERT_TRUE(fast.Insert(InputOf(f)).ok());
  const auto reference = OctomapReference(o, frames, fast);
  const CellDifference d = Compare(KnownCells(fast), KnownCells(*reference));
  const double known = static_cast<double>(d.known_b);
  RecordProperty("known_octomap", static_cast<int>(d.known_b));
  RecordProperty("only_fast", static_cast<int>(d.only_a));
  RecordProperty("only_octomap", static_cast<int>(d.only_b));
  RecordProperty("state_differs", static_cast<int>(d.state_differs));
  std::printf("fast vs octomap: %zu known (octomap), %zu only fast, %zu only octomap, %zu differ in state\n",
              d.known_b, d.only_a, d.only_b, d.state_differs);
  EXPECT_LT(d.only_a + d.only_b + d.state_differs, 0.05 * known);
}

TEST(SemanticOctree, FastModeIsIndependentOfTheThreadCount) {
  const auto frames = Frames();
  OctreeOptions o;
  o.resolution_m = 0.04;
  o.num_threads = 1;
  SemanticOctree one(o, Semantic());
  o.num_threads = 2;
  SemanticOctree two(o, Semantic());
  for (const RenderedFrame& f : frames) {
    ASSERT_TRUE(one.Insert(InputOf(f, true)).ok());
    ASSERT_TRUE(two.Insert(InputOf(f, true)).ok());
    two.Prune();
  }
  const CellDifference d = Compare(KnownCells(one), KnownCells(two));
  EXPECT_EQ(d.only_a + d.only_b + d.state_differs, 0u);
}

TEST(SemanticOctree, OccupiedVoxelsCarryTheTrueClassAndLieOnTheSurface) {
  const Scene scene;
  OctreeOptions o;
  o.resolution_m = 0.05;
  SemanticOctree map(o, Semantic());
  for (const RenderedFrame& f : Frames()) ASSERT_TRUE(map.Insert(InputOf(f, true)).ok());
  const auto voxels = map.OccupiedVoxels();
  ASSERT_GT(voxels.size(), 1000u);
  size_t labelled = 0, correct = 0, near_surface = 0;
  for (const OctreeVoxel& v : voxels) {
    // A cell holding a surface point has its centre within half a cell diagonal of the surface.
    near_surface += scene.SurfaceDistance(v.center) <= 0.5 * std::sqrt(3.0) * v.size + 1e-6 ? 1 : 0;
    if (v.label == 0) continue;
    ++labelled;
    correct += v.label == scene.SurfaceLabel(v.center) ? 1 : 0;
  }
  EXPECT_EQ(near_surface, voxels.size());
  EXPECT_EQ(labelled, voxels.size());
  EXPECT_GE(static_cast<double>(correct), 0.95 * static_cast<double>(labelled));
  // Free space: the camera positions and the room between them and the box are free.
  EXPECT_EQ(map.StateAt(ViewPoses()[0].translation), OctreeCellState::kFree);
  EXPECT_EQ(map.StateAt(Eigen::Vector3d(0.6, 0.0, 0.8)), OctreeCellState::kFree);
  // The box top (z = 0.5, a cell border) is occupied in the cell below or above it.
  EXPECT_TRUE(map.StateAt(Eigen::Vector3d(0.6, 0.0, 0.475)) == OctreeCellState::kOccupied ||
              map.StateAt(Eigen::Vector3d(0.6, 0.0, 0.525)) == OctreeCellState::kOccupied);
  EXPECT_EQ(map.StateAt(Eigen::Vector3d(0.6, 0.0, 0.25)), OctreeCellState::kUnknown);  // inside the box
}

// Free-space correctness against the analytic truth: cells marked free lie outside the box and
// above the floor / in front of the wall (no surface through them); occupied cells hold a surface.
TEST(SemanticOctree, FreeCellsAreTrulyFreeAndQueriesAnswer) {
  const Scene scene;
  OctreeOptions o;
  o.resolution_m = 0.05;
  SemanticOctree map(o, Semantic());
  for (const RenderedFrame& f : Frames()) ASSERT_TRUE(map.Insert(InputOf(f, true)).ok());
  size_t free = 0, crossed = 0, solid = 0;
  const double half_diagonal = 0.5 * std::sqrt(3.0) * o.resolution_m;
  map.ForEachKnownCell([&](const OctreeCellKey& k, OctreeCellState s) {
    if (s != OctreeCellState::kFree) return;
    const Eigen::Vector3d c((k.x - 32768 + 0.5) * o.resolution_m, (k.y - 32768 + 0.5) * o.resolution_m,
                            (k.z - 32768 + 0.5) * o.resolution_m);
    ++free;
    const double r = half_diagonal;
    const bool in_box = (c.array() > scene.box.lo.array() + r).all() && (c.array() < scene.box.hi.array() - r).all();
    const bool in_solid = in_box || c.z() < -r || c.x() > scene.wall_x + r;  // wholly inside a solid: wrong
    solid += in_solid ? 1 : 0;
    crossed += !in_solid && scene.SurfaceDistance(c) <= r ? 1 : 0;  // a surface crosses the cell
  });
  ASSERT_GT(free, 10000u);
  std::printf("free cells %zu: %zu wholly inside a solid, %zu crossed by a surface (%.2f %%)\n", free, solid, crossed,
              100.0 * static_cast<double>(crossed) / static_cast<double>(free));
  // No free cell lies wholly inside the box, below the floor or behind the wall; the cells a surface
  // crosses are free in front of it (rays to neighbouring points pass them at grazing angles).
  EXPECT_EQ(solid, 0u);
  EXPECT_LE(static_cast<double>(crossed), 0.06 * static_cast<double>(free));

  // Ray cast from the first camera towards the box top: the first occupied cell is on the box.
  const Eigen::Vector3d eye = ViewPoses()[0].translation;
  Eigen::Vector3d hit;
  ASSERT_TRUE(map.CastRay(eye, Eigen::Vector3d(0.6, 0.0, 0.5) - eye, -1.0, &hit));
  EXPECT_LE(scene.SurfaceDistance(hit), half_diagonal + 1e-6);
  EXPECT_EQ(map.LabelAt(hit).label, scene.box.label);
  EXPECT_FALSE(map.CastRay(eye, Eigen::Vector3d(0.6, 0.0, 0.5) - eye, 0.3, &hit));  // out of range
  // Counts in a box: the box's interior is unknown, the air above it free.
  const auto inside = map.CountCells(Eigen::Vector3d(0.45, -0.15, 0.1), Eigen::Vector3d(0.75, 0.15, 0.4));
  EXPECT_EQ(inside.free + inside.occupied, 0u);
  EXPECT_EQ(inside.unknown, 6u * 6u * 6u);
  const auto above = map.CountCells(Eigen::Vector3d(0.45, -0.15, 0.7), Eigen::Vector3d(0.75, 0.15, 0.9));
  EXPECT_EQ(above.occupied, 0u);
  EXPECT_GT(above.free, above.unknown);
}

TEST(SemanticOctree, SavedTreesReadBack) {
  OctreeOptions o;
  o.resolution_m = 0.05;
  SemanticOctree map(o, Semantic());
  for (const RenderedFrame& f : Frames()) ASSERT_TRUE(map.Insert(InputOf(f, true)).ok());
  map.Prune();
  const auto dir = testing::ScratchDir();
  ASSERT_TRUE(map.Save(dir / "map.ot").ok());
  auto loaded = SemanticOctree::Load(dir / "map.ot", Semantic());
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  const CellDifference d = Compare(KnownCells(map), KnownCells(*loaded));
  EXPECT_EQ(d.only_a + d.only_b + d.state_differs, 0u);
  const auto a = map.OccupiedVoxels(), b = loaded->OccupiedVoxels();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].label, b[i].label);
    EXPECT_EQ(a[i].color, b[i].color);
  }

  ASSERT_TRUE(map.SaveColorTree(dir / "map_color.ot", true, IndoorLabelSet()).ok());
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read((dir / "map_color.ot").string()));
  auto* color = dynamic_cast<octomap::ColorOcTree*>(read.get());
  ASSERT_NE(color, nullptr);
  size_t occupied = 0, semantic_colored = 0;
  for (auto it = color->begin_leafs(), end = color->end_leafs(); it != end; ++it) {
    if (!color->isNodeOccupied(*it)) continue;
    ++occupied;
    const auto c = it->getColor();
    const auto p = it.getCoordinate();
    const auto want = IndoorLabelSet().Color(Scene{}.SurfaceLabel(Eigen::Vector3d(p.x(), p.y(), p.z())));
    semantic_colored += (c.r == want[0] && c.g == want[1] && c.b == want[2]) ? 1 : 0;
  }
  EXPECT_EQ(occupied, a.size());
  EXPECT_GE(static_cast<double>(semantic_colored), 0.95 * static_cast<double>(occupied));
  EXPECT_FALSE(SemanticOctree::Load(dir / "map_color.ot", Semantic()).ok());  // another tree type
}

// The 2D slice of the band z in [0.2, 0.4] m: the box's sides and the wall are occupied, the
// box's inside unknown, the room in front of the box free; the YAML places the pixels.
TEST(SemanticOctree, SliceIsAMapServerGrid) {
  OctreeOptions o;
  o.resolution_m = 0.05;
  SemanticOctree map(o, Semantic());
  for (const RenderedFrame& f : Frames()) ASSERT_TRUE(map.Insert(InputOf(f)).ok());
  const auto dir = testing::ScratchDir();
  ASSERT_TRUE(map.SaveSlice(dir / "slice.pgm", dir / "slice.yaml", 0.2, 0.4).ok());
  const auto pgm = ReadFileToString(dir / "slice.pgm");
  const auto yaml = ReadFileToString(dir / "slice.yaml");
  ASSERT_TRUE(pgm.ok() && yaml.ok());
  std::istringstream header(*pgm);
  std::string magic, comment;
  int w = 0, h = 0, maxval = 0;
  header >> magic;
  header.ignore();
  std::getline(header, comment);
  header >> w >> h >> maxval;
  header.ignore();
  ASSERT_EQ(magic, "P5");
  ASSERT_EQ(maxval, 255);
  const size_t offset = static_cast<size_t>(header.tellg());
  ASSERT_EQ(pgm->size(), offset + static_cast<size_t>(w) * h);
  double ox = 0, oy = 0;
  const size_t at = yaml->find("origin: [");
  ASSERT_NE(at, std::string::npos);
  ASSERT_EQ(std::sscanf(yaml->c_str() + at, "origin: [%lf, %lf", &ox, &oy), 2);
  EXPECT_NE(yaml->find("image: slice.pgm"), std::string::npos);
  EXPECT_NE(yaml->find("resolution: 0.05"), std::string::npos);
  auto pixel = [&](double x, double y) {
    const int col = static_cast<int>(std::floor((x - ox) / 0.05)), row = h - 1 - static_cast<int>(std::floor((y - oy) / 0.05));
    EXPECT_TRUE(col >= 0 && col < w && row >= 0 && row < h) << x << " " << y;
    return static_cast<unsigned char>((*pgm)[offset + static_cast<size_t>(row) * w + col]);
  };
  EXPECT_TRUE(pixel(0.29, 0.0) == 0 || pixel(0.31, 0.0) == 0);  // the box's near side x = 0.3, a cell border
  EXPECT_EQ(pixel(0.6, 0.0), 205);          // inside the box
  EXPECT_EQ(pixel(-0.25, 0.0), 254);        // in front of the box
  EXPECT_FALSE(map.SaveSlice(dir / "s.pgm", dir / "s.yaml", 0.4, 0.2).ok());
}

TEST(SemanticOctree, BadOptionsAreRejected) {
  OctreeOptions o;
  o.resolution_m = 0.0;
  EXPECT_FALSE(o.Check().ok());
  o = OctreeOptions{};
  o.prob_hit = 0.4;
  EXPECT_FALSE(o.Check().ok());
  o = OctreeOptions{};
  o.max_depth_m = 0.05;
  EXPECT_FALSE(o.Check().ok());
  EXPECT_FALSE(ParseOctreeInsertMode("slow").ok());
}

}  // namespace
}  // namespace semslam::mapping
