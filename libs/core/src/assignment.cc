#include "semslam/core/assignment.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace semslam {
namespace {

// e-maxx formulation for n <= m, 1-based potentials; a[i][j] for i in [1, n], j in [1, m].
std::vector<int> AssignmentHungarianRows(const std::vector<std::vector<double>>& a, int n, int m) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(m + 1, 0), minv(m + 1, 0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  std::vector<char> used(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a[i0 - 1][j - 1] - u[i0] - v[j];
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
  std::vector<int> row_to_col(n, -1);
  for (int j = 1; j <= m; ++j)
    if (p[j] != 0) row_to_col[p[j] - 1] = j - 1;
  return row_to_col;
}

}  // namespace

std::vector<int> MinCostAssignment(const std::vector<std::vector<double>>& cost,
                                   const std::vector<std::vector<bool>>& allowed) {
  const int rows = static_cast<int>(cost.size());
  const int cols = rows == 0 ? 0 : static_cast<int>(cost[0].size());
  std::vector<int> result(rows, -1);
  if (rows == 0 || cols == 0) return result;
  double max_allowed = 0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (allowed[r][c]) max_allowed = std::max(max_allowed, std::abs(cost[r][c]));
  // An assignment with one more allowed pair is cheaper whatever its allowed costs: with k + 1 <=
  // min(rows, cols) allowed pairs against k, the difference is at least forbidden - (2k + 1) M.
  const double forbidden = (max_allowed + 1.0) * (2.0 * std::min(rows, cols) + 1.0);
  const bool transpose = rows > cols;
  const int n = transpose ? cols : rows, m = transpose ? rows : cols;
  std::vector<std::vector<double>> a(n, std::vector<double>(m));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const int r = transpose ? j : i, c = transpose ? i : j;
      a[i][j] = allowed[r][c] ? cost[r][c] : forbidden;
    }
  const std::vector<int> assigned = AssignmentHungarianRows(a, n, m);
  for (int i = 0; i < n; ++i) {
    if (assigned[i] < 0) continue;
    const int r = transpose ? assigned[i] : i, c = transpose ? i : assigned[i];
    if (allowed[r][c]) result[r] = c;
  }
  return result;
}

}  // namespace semslam
