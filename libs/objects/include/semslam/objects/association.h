// Object association (issue 19 item 2, after 002): the score S = M / N of an observation against a
// map object, N the observation's points and M those with a map-object point within a radius
// (kd-tree, nanoflann), and the optimal assignment of a cost matrix (Hungarian method).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

namespace semslam::objects {

// A kd-tree over a growing cloud (the points are copied; Add appends).
class PointIndex {
 public:
  explicit PointIndex(std::vector<Eigen::Vector3f> points);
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
double OverlapScore(const PointIndex& index, const std::vector<Eigen::Vector3f>& points, double radius,
                    size_t max_points = 0);

// Minimum-cost assignment of rows to columns of a (rows x cols, any shape) cost matrix: core's
// MinCostAssignment (Hungarian, semslam/core/assignment.h) with the pairs whose cost is >=
// forbidden_cost disallowed. Returns, per row, its column or -1 (more rows than columns, or only
// disallowed pairs left); among the assignments with the most allowed pairs, one of minimal cost.
std::vector<int> SolveAssignment(const Eigen::MatrixXd& cost, double forbidden_cost = 1e18);

}  // namespace semslam::objects
