// Grid traversal (Amanatides & Woo) against a brute-force reference: every cell whose half-open box
// [i h, (i + 1) h)^3 holds a point of the segment, ordered by where the segment enters it.
#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "semslam/core/check.h"
#include "semslam/mapping/ray_traversal.h"

namespace semslam::mapping {
namespace {

using Cell = std::tuple<int, int, int>;

Cell ToCell(const Eigen::Vector3i& c) { return {c.x(), c.y(), c.z()}; }

struct RefCell {
  Cell cell;
  long double t_entry, t_exit;
  bool entry_closed;
  // The segment runs through the cell for a positive length, or ends in it.
  bool Passed() const { return t_exit > t_entry || t_entry == 0 || t_exit == 1; }
};

// Parameter interval of segment a -> b inside the half-open slab [lo, hi) of one axis, intersected
// with [0, 1]; lo/hi closedness tracked. Empty -> false.
struct Interval {
  long double lo = 0, hi = 1;
  bool lo_closed = true, hi_closed = true;
  bool Empty() const { return lo > hi || (lo == hi && !(lo_closed && hi_closed)); }
  void Intersect(long double l, bool lc, long double h, bool hc) {
    if (l > lo || (l == lo && !lc)) lo = l, lo_closed = lc;
    if (h < hi || (h == hi && !hc)) hi = h, hi_closed = hc;
  }
};

std::vector<RefCell> BruteForce(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double h) {
  int lo[3], hi[3];
  for (int i = 0; i < 3; ++i) {
    lo[i] = static_cast<int>(std::floor(std::min(a[i], b[i]) / h)) - 1;
    hi[i] = static_cast<int>(std::floor(std::max(a[i], b[i]) / h)) + 1;
  }
  std::vector<RefCell> out;
  for (int x = lo[0]; x <= hi[0]; ++x)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int z = lo[2]; z <= hi[2]; ++z) {
        const int idx[3] = {x, y, z};
        Interval t;
        for (int i = 0; i < 3 && !t.Empty(); ++i) {
          const long double a_i = a[i], d = static_cast<long double>(b[i]) - a_i;
          const long double c0 = idx[i] * static_cast<long double>(h), c1 = (idx[i] + 1) * static_cast<long double>(h);
          if (d > 0)
            t.Intersect((c0 - a_i) / d, true, (c1 - a_i) / d, false);
          else if (d < 0)
            t.Intersect((c1 - a_i) / d, false, (c0 - a_i) / d, true);
          else if (!(a_i >= c0 && a_i < c1))
            t.lo = 2;  // empty
        }
        if (!t.Empty()) out.push_back({{x, y, z}, t.lo, t.hi, t.lo_closed});
      }
  // By entry; at equal entries a cell entered at a closed end (the point cell of a face or corner
  // crossing) comes first.
  std::sort(out.begin(), out.end(), [](const RefCell& p, const RefCell& q) {
    return p.t_entry != q.t_entry ? p.t_entry < q.t_entry : p.entry_closed > q.entry_closed;
  });
  return out;
}

// Whether the closed box of `cell` touches the segment (cells the walk may add at exact edge and
// corner passes).
bool Touches(const Cell& cell, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double h) {
  const int idx[3] = {std::get<0>(cell), std::get<1>(cell), std::get<2>(cell)};
  long double lo = 0, hi = 1;
  for (int i = 0; i < 3; ++i) {
    const long double a_i = a[i], d = static_cast<long double>(b[i]) - a_i;
    const long double c0 = idx[i] * static_cast<long double>(h), c1 = (idx[i] + 1) * static_cast<long double>(h);
    if (d == 0) {
      if (a_i < c0 || a_i > c1) return false;
      continue;
    }
    long double t0 = (c0 - a_i) / d, t1 = (c1 - a_i) / d;
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  return lo <= hi;
}

void ExpectFaceConnected(const std::vector<GridCell>& cells) {
  for (size_t i = 1; i < cells.size(); ++i)
    EXPECT_EQ((cells[i].index - cells[i - 1].index).cwiseAbs().sum(), 1) << "step " << i;
}

// The walk equals the reference cell for cell, with matching entry and exit parameters.
void ExpectMatchesBruteForce(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double h) {
  const std::vector<GridCell> cells = CellsOnSegment(a, b, h);
  const std::vector<RefCell> ref = BruteForce(a, b, h);
  ASSERT_EQ(cells.size(), ref.size()) << a.transpose() << " -> " << b.transpose() << " h " << h;
  for (size_t i = 0; i < cells.size(); ++i) {
    EXPECT_EQ(ToCell(cells[i].index), ref[i].cell) << i;
    EXPECT_NEAR(cells[i].t_entry, static_cast<double>(ref[i].t_entry), 1e-9) << i;
    EXPECT_NEAR(cells[i].t_exit, static_cast<double>(ref[i].t_exit), 1e-9) << i;
  }
  ExpectFaceConnected(cells);
}

std::vector<Cell> Indices(const std::vector<GridCell>& cells) {
  std::vector<Cell> out;
  for (const GridCell& c : cells) out.push_back(ToCell(c.index));
  return out;
}

TEST(RayTraversal, AxisParallelRays) {
  EXPECT_EQ(Indices(CellsOnSegment({0.5, 0.5, 0.5}, {3.5, 0.5, 0.5}, 1.0)),
            (std::vector<Cell>{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}));
  ExpectMatchesBruteForce({0.5, 0.5, 0.5}, {3.5, 0.5, 0.5}, 1.0);
  // Negative coordinates, along -y, cell size 0.5: y cells -1 ... -8.
  const auto cells = CellsOnSegment({-0.25, -0.25, 2.1}, {-0.25, -3.75, 2.1}, 0.5);
  ASSERT_EQ(cells.size(), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(ToCell(cells[i].index), Cell(-1, -1 - i, 4)) << i;
  EXPECT_EQ(cells.front().t_entry, 0.0);
  EXPECT_EQ(cells.back().t_exit, 1.0);
  ExpectMatchesBruteForce({-0.25, -0.25, 2.1}, {-0.25, -3.75, 2.1}, 0.5);
  ExpectMatchesBruteForce({0.1, 0.2, -0.3}, {0.1, 0.2, 1.7}, 0.25);
}

TEST(RayTraversal, SegmentsEndingAndStartingOnFaces) {
  // Ends exactly on the face x = 2: the end point belongs to cell 2 (half-open cells).
  EXPECT_EQ(Indices(CellsOnSegment({0.5, 0.5, 0.5}, {2.0, 0.5, 0.5}, 1.0)),
            (std::vector<Cell>{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}));
  ExpectMatchesBruteForce({0.5, 0.5, 0.5}, {2.0, 0.5, 0.5}, 1.0);
  // Starts on a face going down: cells 2, 1, 0.
  EXPECT_EQ(Indices(CellsOnSegment({2.0, 0.5, 0.5}, {0.5, 0.5, 0.5}, 1.0)),
            (std::vector<Cell>{{2, 0, 0}, {1, 0, 0}, {0, 0, 0}}));
  ExpectMatchesBruteForce({2.0, 0.5, 0.5}, {0.5, 0.5, 0.5}, 1.0);
  // Negative side, ending on the face x = -1 going down: ends in cell -1.
  ExpectMatchesBruteForce({0.75, 0.25, -0.5}, {-1.0, 0.25, -0.5}, 0.25);
  // Diagonal ending on a face.
  ExpectMatchesBruteForce({0.3, 0.1, 0.2}, {1.0, 0.7, 0.45}, 0.5);
}

TEST(RayTraversal, DegenerateSegments) {
  // A point: its cell, t from 0 to 1.
  const auto point = CellsOnSegment({-0.3, 0.2, 5.0}, {-0.3, 0.2, 5.0}, 0.1);
  ASSERT_EQ(point.size(), 1u);
  EXPECT_EQ(ToCell(point[0].index), Cell(-3, 2, 50));
  EXPECT_EQ(point[0].t_entry, 0.0);
  EXPECT_EQ(point[0].t_exit, 1.0);
  // Inside one cell.
  ExpectMatchesBruteForce({0.1, 0.1, 0.1}, {0.9, 0.8, 0.7}, 1.0);
}

TEST(RayTraversal, ExactCornerPassStaysFaceConnected) {
  // Through the edge x = y = 1: the half-open reference has (0,0,0) and (1,1,0); the walk visits
  // one of the two cells touching the edge in between.
  const Eigen::Vector3d a(0.5, 0.5, 0.5), b(1.5, 1.5, 0.5);
  const auto cells = CellsOnSegment(a, b, 1.0);
  ExpectFaceConnected(cells);
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_EQ(ToCell(cells.front().index), Cell(0, 0, 0));
  EXPECT_EQ(ToCell(cells.back().index), Cell(1, 1, 0));
  EXPECT_TRUE(Touches(ToCell(cells[1].index), a, b, 1.0));
  // Through the corner (1, 1, 1) with negative direction components mixed in: the segment only
  // touches cell (1, 1, 1) at the corner point; every cell it runs through is visited.
  const Eigen::Vector3d c(1.5, 0.5, 1.5), d(0.5, 1.5, 0.5);
  const auto through = CellsOnSegment(c, d, 1.0);
  ExpectFaceConnected(through);
  EXPECT_EQ(ToCell(through.front().index), Cell(1, 0, 1));
  EXPECT_EQ(ToCell(through.back().index), Cell(0, 1, 0));
  std::set<Cell> visited;
  for (const auto& g : through) {
    EXPECT_TRUE(Touches(ToCell(g.index), c, d, 1.0));
    visited.insert(ToCell(g.index));
  }
  for (const RefCell& r : BruteForce(c, d, 1.0)) {
    if (r.Passed()) {
      EXPECT_EQ(visited.count(r.cell), 1u);
    }
  }
}

TEST(RayTraversal, RandomSegmentsMatchBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-3.0, 3.0);
  for (int trial = 0; trial < 400; ++trial) {
    const double h = trial % 3 == 0 ? 1.0 : (trial % 3 == 1 ? 0.3 : 0.07);
    const Eigen::Vector3d a(coord(rng), coord(rng), coord(rng));
    Eigen::Vector3d b(coord(rng), coord(rng), coord(rng));
    if (trial % 5 == 0) b = a + (b - a) * 0.1;  // short ones too
    ExpectMatchesBruteForce(a, b, h);
    if (HasFailure()) return;
  }
}

TEST(RayTraversal, StopsWhenTheVisitorSaysSo) {
  int visited = 0;
  ForEachCellOnSegment({0.5, 0.5, 0.5}, {9.5, 0.5, 0.5}, 1.0, [&](const Eigen::Vector3i&, double, double) {
    return ++visited < 3;
  });
  EXPECT_EQ(visited, 3);
  EXPECT_THROW(CellsOnSegment({0, 0, 0}, {1, 1, 1}, 0.0), CheckError);
}

// The float unit-grid walks (block collection) end exactly in floor(b) and visit the reference cells.
TEST(RayTraversal, UnitGridWalksMatchBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> coord(-4.0f, 4.0f), offset(-0.45f, 0.45f);
  for (int trial = 0; trial < 400; ++trial) {
    const Eigen::Vector3f a(coord(rng), coord(rng), coord(rng));
    const bool short_segment = trial % 2 == 0;
    const Eigen::Vector3f b =
        short_segment ? Eigen::Vector3f(a + Eigen::Vector3f(offset(rng), offset(rng), offset(rng)))
                      : Eigen::Vector3f(coord(rng), coord(rng), coord(rng));
    std::vector<Cell> walked;
    auto visit = [&](int x, int y, int z) { walked.push_back({x, y, z}); };
    ForEachUnitCellOnSegment(a, b, visit);
    std::vector<Cell> expected;
    for (const RefCell& r : BruteForce(a.cast<double>(), b.cast<double>(), 1.0)) expected.push_back(r.cell);
    EXPECT_EQ(walked, expected) << trial;
    if (short_segment) {
      std::vector<Cell> short_walk;
      ForEachUnitCellOnShortSegment(a, b, [&](int x, int y, int z) { short_walk.push_back({x, y, z}); });
      EXPECT_EQ(short_walk, expected) << trial;
    }
    if (HasFailure()) return;
  }
  // Axis-parallel and ending on a face, negative side.
  std::vector<Cell> walked;
  ForEachUnitCellOnSegment(Eigen::Vector3f(-0.5f, 0.5f, 0.5f), Eigen::Vector3f(-3.0f, 0.5f, 0.5f),
                           [&](int x, int y, int z) { walked.push_back({x, y, z}); });
  EXPECT_EQ(walked, (std::vector<Cell>{{-1, 0, 0}, {-2, 0, 0}, {-3, 0, 0}}));
}

}  // namespace
}  // namespace semslam::mapping
