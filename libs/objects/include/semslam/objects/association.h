// Object association (issue 19 item 2, after 002): the score S = M / N of an observation against a
// map object, N the observation's points and M those with a map-object point within a radius
// (a hashed uniform grid of the map object's points), and the optimal assignment of a cost matrix
// (Hungarian method).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

namespace semslam::objects {

// A fixed-radius neighbour index over a growing cloud (the points are copied; Add appends): a hash
// map from cells of a uniform grid of side cell_size_m (the association radius is the natural
// choice: a query then visits at most 3 x 3 x 3 cells) to the points inside them. HasNeighbor is
// exact for any radius: it tests the distance (squared, in float, as a kd-tree would) to every
// point of each cell the ball touches, the point's own cell first, and stops at the first hit.
// Adding n points costs n hash look-ups (no rebuild, unlike a kd-tree).
class PointIndex {
 public:
  explicit PointIndex(std::vector<Eigen::Vector3f> points, double cell_size_m = 0.02);
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;

  size_t size() const;
  void Add(const std::vector<Eigen::Vector3f>& points);
  // Whether a point of the cloud lies within `radius` of p (closed ball).
  bool HasNeighbor(const Eigen::Vector3f& p, double radius) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// S = M / N: the share of `points` with a point of `index` within radius; 0 for no points. With
// max_points > 0 and more points than that, on every k-th point only (k = ceil(N / max_points)).
// With stop_below > 0 the count stops as soon as S can no longer reach stop_below (the points left
// could not lift it there) and returns a value below stop_below (an upper bound of S); S itself
// whenever S >= stop_below, so a caller that rejects scores below stop_below decides the same.
double OverlapScore(const PointIndex& index, const std::vector<Eigen::Vector3f>& points, double radius,
                    size_t max_points = 0, double stop_below = 0);

// Minimum-cost assignment of rows to columns of a (rows x cols, any shape) cost matrix: core's
// MinCostAssignment (Hungarian, semslam/core/assignment.h) with the pairs whose cost is >=
// forbidden_cost disallowed. Returns, per row, its column or -1 (more rows than columns, or only
// disallowed pairs left); among the assignments with the most allowed pairs, one of minimal cost.
std::vector<int> SolveAssignment(const Eigen::MatrixXd& cost, double forbidden_cost = 1e18);

}  // namespace semslam::objects
