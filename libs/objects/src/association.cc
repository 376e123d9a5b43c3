#include "semslam/objects/association.h"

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
namespace {

// Hungarian method for rows <= cols (e-maxx formulation with potentials): assignment[row] = col.
std::vector<int> AssociationHungarian(const Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(a.cols());
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(m + 1, 0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) minv[j] = cur, way[j] = j0;
        if (minv[j] < delta) delta = minv[j], j1 = j;
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) u[p[j]] += delta, v[j] -= delta;
        else minv[j] -= delta;
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> assignment(n, -1);
  for (int j = 1; j <= m; ++j)
    if (p[j] != 0) assignment[p[j] - 1] = j - 1;
  return assignment;
}

}  // namespace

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
  std::vector<int> out(rows, -1);
  if (rows == 0 || cols == 0) return out;
  // Forbidden pairs cost more than any full assignment of allowed pairs.
  double max_allowed = 0;
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      if (cost(i, j) < forbidden_cost) max_allowed = std::max(max_allowed, std::abs(cost(i, j)));
  const double big = (max_allowed + 1) * (std::max(rows, cols) + 1);
  Eigen::MatrixXd c = cost.unaryExpr([&](double x) { return x < forbidden_cost ? x : big; });
  if (rows <= cols) {
    out = AssociationHungarian(c);
  } else {
    const std::vector<int> by_col = AssociationHungarian(c.transpose());
    for (int j = 0; j < cols; ++j)
      if (by_col[j] >= 0) out[by_col[j]] = j;
  }
  for (int i = 0; i < rows; ++i)
    if (out[i] >= 0 && !(cost(i, out[i]) < forbidden_cost)) out[i] = -1;
  return out;
}

}  // namespace semslam::objects

#pragma GCC diagnostic pop
