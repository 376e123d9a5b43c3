#include "semslam/mapping/ray_traversal.h"

#include "semslam/core/check.h"

namespace semslam::mapping {

std::vector<GridCell> CellsOnSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double cell_size) {
  SEMSLAM_CHECK_MSG(cell_size > 0.0 && std::isfinite(cell_size), "CellsOnSegment: cell size must be > 0");
  SEMSLAM_CHECK_MSG(a.allFinite() && b.allFinite(), "CellsOnSegment: segment end points must be finite");
  std::vector<GridCell> cells;
  ForEachCellOnSegment(a, b, cell_size, [&](const Eigen::Vector3i& cell, double t_entry, double t_exit) {
    cells.push_back({cell, t_entry, t_exit});
    return true;
  });
  return cells;
}

}  // namespace semslam::mapping
