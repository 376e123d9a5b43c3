#include "semslam/objects/association.h"

#include "semslam/core/assignment.h"

#include <algorithm>
#include <limits>

// GCC 12 reports nanoflann's dynamic index (root_bbox of a tree not built yet) as maybe
// uninitialized where it inlines it into this file; nanoflann sets it before any search.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <nanoflann.hpp>

namespace semslam::objects {
namespace internal {

// The kd-tree's view of a cloud (named outside the anonymous namespace: PointIndex::Impl holds it).
struct AssociationCloudAdaptor {
  const std::vector<Eigen::Vector3f>* points = nullptr;
  size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
// Dynamic (a forest of static trees of sizes 2^k, nanoflann's addPoints): a merge adds only the
// new points, amortized O(log n) rebuild work per point.
using AssociationKdTree =
    nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<float, AssociationCloudAdaptor>,
                                               AssociationCloudAdaptor, 3, uint32_t>;

}  // namespace internal
struct PointIndex::Impl {
  std::vector<Eigen::Vector3f> points;
  internal::AssociationCloudAdaptor adaptor;
  std::unique_ptr<internal::AssociationKdTree> tree;
};

PointIndex::PointIndex(std::vector<Eigen::Vector3f> points) : impl_(std::make_unique<Impl>()) {
  impl_->points = std::move(points);
  impl_->adaptor.points = &impl_->points;
  impl_->tree = std::make_unique<internal::AssociationKdTree>(3, impl_->adaptor,
                                                              nanoflann::KDTreeSingleIndexAdaptorParams(10));
}
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

size_t PointIndex::size() const { return impl_->points.size(); }

void PointIndex::Add(const std::vector<Eigen::Vector3f>& points) {
  if (points.empty()) return;
  const uint32_t first = static_cast<uint32_t>(impl_->points.size());
  impl_->points.insert(impl_->points.end(), points.begin(), points.end());
  impl_->tree->addPoints(first, static_cast<uint32_t>(impl_->points.size() - 1));
}

bool PointIndex::HasNeighbor(const Eigen::Vector3f& p, double radius) const {
  if (impl_->points.empty()) return false;
  uint32_t idx = 0;
  float d2 = 0;
  nanoflann::KNNResultSet<float, uint32_t> result(1);
  result.init(&idx, &d2);
  impl_->tree->findNeighbors(result, p.data(), nanoflann::SearchParams());
  return result.size() > 0 && static_cast<double>(d2) <= radius * radius;
}

double OverlapScore(const PointIndex& index, const std::vector<Eigen::Vector3f>& points, double radius,
                    size_t max_points) {
  if (points.empty()) return 0;
  const size_t step = max_points > 0 ? (points.size() + max_points - 1) / max_points : 1;
  size_t m = 0, n = 0;
  for (size_t i = 0; i < points.size(); i += step, ++n) m += index.HasNeighbor(points[i], radius);
  return static_cast<double>(m) / static_cast<double>(n);
}

std::vector<int> SolveAssignment(const Eigen::MatrixXd& cost, double forbidden_cost) {
  const int rows = static_cast<int>(cost.rows()), cols = static_cast<int>(cost.cols());
  std::vector<std::vector<double>> c(rows, std::vector<double>(cols));
  std::vector<std::vector<bool>> allowed(rows, std::vector<bool>(cols));
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      c[i][j] = cost(i, j);
      allowed[i][j] = cost(i, j) < forbidden_cost;
    }
  return MinCostAssignment(c, allowed);
}

}  // namespace semslam::objects

#pragma GCC diagnostic pop
