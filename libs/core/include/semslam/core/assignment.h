// Minimum-cost assignment (Hungarian / Kuhn-Munkres, O(n^2 m)), the one definition the object map
// (libs/objects: observation-object and box-track matching) and the object metrics (libs/eval:
// CLEAR-MOT's per-frame matching, IDF1's global matching) use.
#pragma once

#include <vector>

namespace semslam {

// cost[r][c] for r < rows, c < cols (every row the same length); allowed[r][c] false: never
// assigned. Returns, per row, its column or -1: among the assignments with the most allowed pairs,
// one of minimal total cost (disallowed pairs cost more than any sum of allowed ones and are
// dropped afterwards). Deterministic.
std::vector<int> MinCostAssignment(const std::vector<std::vector<double>>& cost,
                                   const std::vector<std::vector<bool>>& allowed);

}  // namespace semslam
