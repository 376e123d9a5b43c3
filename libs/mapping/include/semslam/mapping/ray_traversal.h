// Cells of a regular 3D grid along a segment: Amanatides & Woo's DDA ("A Fast Voxel Traversal
// Algorithm for Ray Tracing", 1987). Cell (i, j, k) of a grid with cell size h covers
// [i h, (i + 1) h) x [j h, (j + 1) h) x [k h, (k + 1) h), so a point on a face belongs to the cell
// above it and a segment ending exactly on a face ends in the cell behind that face.
//
// The walk starts in the cell of a, moves one face-neighbour at a time in the order the segment
// crosses the cell faces, and ends in the cell of b: every cell the segment runs through (for a
// positive length, or that holds an end point) is visited once, in order. Where the segment passes
// exactly through an edge or a corner of the grid, the walk stays face-connected: it steps through
// one of the cells that touch that edge or corner, and a cell the segment only touches in that one
// point may be left out. Callers get the integer cell index and the segment parameters t in
// [0, 1] (point a + t (b - a)) where the segment enters and leaves the cell.
//
// Used by the ray-casting TSDF integrators (voxels along a ray), the projective integrator's block
// collection (blocks along a truncation band) and usable for free-space clearing in any voxel or
// block grid (pass the block size as cell size for a block walk).
#pragma once

#include <cmath>
#include <cstdlib>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace semslam::mapping {

// One visited cell.
struct GridCell {
  Eigen::Vector3i index;
  double t_entry = 0.0, t_exit = 0.0;  // segment parameters, 0 <= t_entry <= t_exit <= 1
};

// Iterator over the cells of segment a -> b (double precision, any cell size > 0):
//   for (GridRayTraversal it(a, b, h); !it.done(); it.Next()) Use(it.cell());
// The walk takes at most 1 + |floor(b / h) - floor(a / h)|_1 steps and stops as soon as the next
// face crossing would lie beyond b.
class GridRayTraversal {
 public:
  GridRayTraversal(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double cell_size) {
    const double inv_h = 1.0 / cell_size;
    const Eigen::Vector3d d = b - a;
    remaining_ = 0;
    for (int i = 0; i < 3; ++i) {
      idx_[i] = static_cast<int>(std::floor(a[i] * inv_h));
      const int end = static_cast<int>(std::floor(b[i] * inv_h));
      remaining_ += std::abs(end - idx_[i]);
      if (d[i] > 0) {
        step_[i] = 1;
        t_delta_[i] = cell_size / d[i];
        t_max_[i] = ((idx_[i] + 1) * cell_size - a[i]) / d[i];
      } else if (d[i] < 0) {
        step_[i] = -1;
        t_delta_[i] = -cell_size / d[i];
        t_max_[i] = (idx_[i] * cell_size - a[i]) / d[i];
      } else {
        step_[i] = 0;
        t_delta_[i] = std::numeric_limits<double>::infinity();
        t_max_[i] = std::numeric_limits<double>::infinity();
      }
    }
  }

  bool done() const { return done_; }
  Eigen::Vector3i cell() const { return Eigen::Vector3i(idx_[0], idx_[1], idx_[2]); }
  int x() const { return idx_[0]; }
  int y() const { return idx_[1]; }
  int z() const { return idx_[2]; }
  // Where the segment enters / leaves the current cell.
  double t_entry() const { return t_entry_; }
  double t_exit() const { return std::min(1.0, t_max_[NextAxis()]); }

  // Moves to the next cell (or sets done()).
  void Next() {
    if (remaining_ == 0) {
      done_ = true;
      return;
    }
    const int axis = NextAxis();
    if (t_max_[axis] > 1.0) {
      done_ = true;
      return;
    }
    t_entry_ = t_max_[axis];
    idx_[axis] += step_[axis];
    t_max_[axis] += t_delta_[axis];
    --remaining_;
  }

 private:
  // The axis whose face the segment crosses next (ties: the later axis).
  int NextAxis() const {
    return t_max_[0] < t_max_[1] ? (t_max_[0] < t_max_[2] ? 0 : 2) : (t_max_[1] < t_max_[2] ? 1 : 2);
  }

  int idx_[3], step_[3];
  double t_max_[3], t_delta_[3];
  double t_entry_ = 0.0;
  int remaining_;
  bool done_ = false;
};

// Calls visit(const Eigen::Vector3i& cell, double t_entry, double t_exit) for every cell of
// segment a -> b in order; visit returns false to stop.
template <typename Visit>
void ForEachCellOnSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double cell_size, Visit&& visit) {
  for (GridRayTraversal it(a, b, cell_size); !it.done(); it.Next())
    if (!visit(it.cell(), it.t_entry(), it.t_exit())) return;
}

// Every cell of segment a -> b, in order.
std::vector<GridCell> CellsOnSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double cell_size);

// ---- Unit-grid walks in float (the projective integrator's block collection) ------------------
// a and b are in cell units (world / cell size). These walks end exactly in cell floor(b): they
// visit exactly 1 + |floor(b) - floor(a)|_1 cells, stepping only along axes that have not reached
// floor(b) yet, so float rounding can reorder near-simultaneous crossings but never overshoot.
// visit(int x, int y, int z).
template <typename Visit>
inline void ForEachUnitCellOnSegment(const Eigen::Vector3f& a, const Eigen::Vector3f& b, Visit&& visit) {
  int idx[3], end[3], step[3];
  float t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    idx[i] = static_cast<int>(std::floor(a[i]));
    end[i] = static_cast<int>(std::floor(b[i]));
    const float d = b[i] - a[i];
    if (idx[i] == end[i]) {
      step[i] = 0;
      t_delta[i] = 0.0f;
      t_max[i] = std::numeric_limits<float>::infinity();
    } else if (d > 0.0f) {
      step[i] = 1;
      t_delta[i] = 1.0f / d;
      t_max[i] = (static_cast<float>(idx[i] + 1) - a[i]) / d;
    } else {
      step[i] = -1;
      t_delta[i] = -1.0f / d;
      t_max[i] = (a[i] - static_cast<float>(idx[i])) / -d;
    }
  }
  visit(idx[0], idx[1], idx[2]);
  while (idx[0] != end[0] || idx[1] != end[1] || idx[2] != end[2]) {
    // Axes that reached their end cell have t_max = inf, so the minimum is an axis still to step.
    const int axis = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    idx[axis] += step[axis];
    t_max[axis] = idx[axis] == end[axis] ? std::numeric_limits<float>::infinity() : t_max[axis] + t_delta[axis];
    visit(idx[0], idx[1], idx[2]);
  }
}

// ForEachUnitCellOnSegment for a segment no longer than one cell along every axis (floor(a) and
// floor(b) differ by at most 1 per axis; the caller guarantees it): the cells are floor(a) and one
// more per face crossed, in the order of the crossings, found without divisions (crossing times
// num_i / den_i compared by cross-multiplying).
template <typename Visit>
inline void ForEachUnitCellOnShortSegment(const Eigen::Vector3f& a, const Eigen::Vector3f& b, Visit&& visit) {
  int idx[3], step[3];
  float num[3], den[3];
  int axes[3], n = 0;
  for (int i = 0; i < 3; ++i) {
    const float fa = std::floor(a[i]);
    idx[i] = static_cast<int>(fa);
    step[i] = static_cast<int>(std::floor(b[i])) - idx[i];  // -1, 0 or 1
    if (step[i] == 0) continue;
    den[i] = std::abs(b[i] - a[i]);
    num[i] = step[i] > 0 ? (fa + 1.0f - a[i]) : (a[i] - fa);
    axes[n++] = i;
  }
  // Crossed axes in the order of their crossing times (at most 3: insertion sort).
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && num[axes[j]] * den[axes[j - 1]] < num[axes[j - 1]] * den[axes[j]]; --j)
      std::swap(axes[j], axes[j - 1]);
  visit(idx[0], idx[1], idx[2]);
  for (int i = 0; i < n; ++i) {
    idx[axes[i]] += step[axes[i]];
    visit(idx[0], idx[1], idx[2]);
  }
}

}  // namespace semslam::mapping
