#include "semslam/objects/association.h"

#include "semslam/core/assignment.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace semslam::objects {
namespace {

// A cell's key: 21 bits per axis around 0 (+-20 km at 2 cm cells).
constexpr int64_t kAssociationCellOffset = int64_t{1} << 20;

int64_t AssociationCellCoord(double v, double cell) { return static_cast<int64_t>(std::floor(v / cell)); }

int64_t AssociationCellKey(int64_t x, int64_t y, int64_t z) {
  return ((x + kAssociationCellOffset) << 42) | ((y + kAssociationCellOffset) << 21) | (z + kAssociationCellOffset);
}

// Whether a point of `cell` lies within the closed ball: the squared distance summed in float
// over x, y, z (as nanoflann's L2_Simple_Adaptor), compared in double.
bool AssociationCellHit(const std::vector<Eigen::Vector3f>& cell, const Eigen::Vector3f& p, double r2) {
  for (const Eigen::Vector3f& q : cell) {
    const float dx = p.x() - q.x(), dy = p.y() - q.y(), dz = p.z() - q.z();
    float d2 = dx * dx;
    d2 += dy * dy;
    d2 += dz * dz;
    if (static_cast<double>(d2) <= r2) return true;
  }
  return false;
}

}  // namespace

struct PointIndex::Impl {
  double cell = 0.02;
  size_t size = 0;
  std::unordered_map<int64_t, uint32_t> cell_of_key;  // key -> index into cells
  std::vector<std::vector<Eigen::Vector3f>> cells;

  const std::vector<Eigen::Vector3f>* Find(int64_t x, int64_t y, int64_t z) const {
    const auto it = cell_of_key.find(AssociationCellKey(x, y, z));
    return it == cell_of_key.end() ? nullptr : &cells[it->second];
  }
};

PointIndex::PointIndex(std::vector<Eigen::Vector3f> points, double cell_size_m) : impl_(std::make_unique<Impl>()) {
  impl_->cell = cell_size_m > 0 ? cell_size_m : 0.02;
  Add(points);
}
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

size_t PointIndex::size() const { return impl_->size; }

void PointIndex::Add(const std::vector<Eigen::Vector3f>& points) {
  Impl& m = *impl_;
  for (const Eigen::Vector3f& p : points) {
    const int64_t key = AssociationCellKey(AssociationCellCoord(p.x(), m.cell), AssociationCellCoord(p.y(), m.cell),
                                           AssociationCellCoord(p.z(), m.cell));
    const auto [it, inserted] = m.cell_of_key.try_emplace(key, static_cast<uint32_t>(m.cells.size()));
    if (inserted) m.cells.emplace_back();
    m.cells[it->second].push_back(p);
  }
  m.size += points.size();
}

bool PointIndex::HasNeighbor(const Eigen::Vector3f& p, double radius) const {
  const Impl& m = *impl_;
  if (m.size == 0 || !(radius >= 0)) return false;
  const double r2 = radius * radius, c = m.cell;
  const Eigen::Vector3d pd = p.cast<double>();
  int64_t own[3], lo[3], hi[3];
  // The cells the ball touches, widened by 1 um so that a float distance rounded down to the
  // radius is never in a cell left out; the distance test decides.
  const double reach = radius + 1e-6;
  for (int a = 0; a < 3; ++a) {
    own[a] = AssociationCellCoord(pd[a], c);
    lo[a] = AssociationCellCoord(pd[a] - reach, c);
    hi[a] = AssociationCellCoord(pd[a] + reach, c);
  }
  if (const auto* cell = m.Find(own[0], own[1], own[2]); cell && AssociationCellHit(*cell, p, r2)) return true;
  const double reach2 = reach * reach;
  for (int64_t x = lo[0]; x <= hi[0]; ++x) {
    const double gx = std::max({0.0, x * c - pd.x(), pd.x() - (x + 1) * c});
    for (int64_t y = lo[1]; y <= hi[1]; ++y) {
      const double gy = std::max({0.0, y * c - pd.y(), pd.y() - (y + 1) * c});
      if (gx * gx + gy * gy > reach2) continue;
      for (int64_t z = lo[2]; z <= hi[2]; ++z) {
        if (x == own[0] && y == own[1] && z == own[2]) continue;
        const double gz = std::max({0.0, z * c - pd.z(), pd.z() - (z + 1) * c});
        if (gx * gx + gy * gy + gz * gz > reach2) continue;  // the cell's box is beyond the ball
        if (const auto* cell = m.Find(x, y, z); cell && AssociationCellHit(*cell, p, r2)) return true;
      }
    }
  }
  return false;
}

double OverlapScore(const PointIndex& index, const std::vector<Eigen::Vector3f>& points, double radius,
                    size_t max_points, double stop_below) {
  if (points.empty()) return 0;
  const size_t step = max_points > 0 ? (points.size() + max_points - 1) / max_points : 1;
  const size_t n = (points.size() + step - 1) / step;
  size_t m = 0, k = 0;
  for (size_t i = 0; i < points.size(); i += step, ++k) {
    m += index.HasNeighbor(points[i], radius);
    if (stop_below > 0) {
      const double bound = static_cast<double>(m + (n - k - 1)) / static_cast<double>(n);
      if (bound < stop_below) return bound;
    }
  }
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

