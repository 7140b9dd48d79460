// Linear assignment (Hungarian method) used to match predicted parts to ground-truth slots inside
// each equivalence class before the loss and the metrics (REFERENCE.md "Training").
#pragma once

#include <vector>

namespace partasm::model {

/// Minimum-cost perfect matching of an n x n cost matrix (row-major, n*n finite values).
/// Returns assignment[row] = column. O(n^3) (Kuhn-Munkres with potentials). Ties are broken
/// towards the identity so that equal costs keep parts in place. n == 0 gives an empty result.
/// Precondition (asserted): cost.size() == n * n.
std::vector<int> solve_assignment(const std::vector<double>& cost, int n);

}  // namespace partasm::model
