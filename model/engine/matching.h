// Linear assignment (Hungarian method) used to match predicted parts to ground-truth slots inside
// each equivalence class before the loss and the metrics (REFERENCE.md "Training").
#pragma once

#include <limits>
#include <vector>

namespace partasm::model {

/// Minimum-cost perfect matching of an n x n cost matrix (row-major, n*n finite values).
/// Returns assignment[row] = column. O(n^3) (Kuhn-Munkres with potentials). Ties are broken
/// towards the identity so that equal costs keep parts in place. n == 0 gives an empty result.
/// Precondition (asserted): cost.size() == n * n.
///
/// With a finite `budget` and costs that are all >= 0, the solve stops as soon as it knows that
/// the assignment it would return costs more than `budget` (rows are added one at a time, and
/// the cheapest assignment of the rows so far never costs more than the whole one), and returns
/// an empty vector: what a search for the cheapest of many matrices skips with.
std::vector<int> solve_assignment(const std::vector<double>& cost, int n,
                                  double budget = std::numeric_limits<double>::infinity());

}  // namespace partasm::model
