// The Hungarian method (Kuhn-Munkres with potentials) for square cost matrices.
#include "model/engine/matching.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/error.h"

namespace partasm::model {

std::vector<int> solve_assignment(const std::vector<double>& cost_in, int n, double budget) {
    PARTASM_ASSERT(n >= 0 && cost_in.size() == static_cast<std::size_t>(n) * n,
                   "solve_assignment: cost matrix must be n x n");
    if (n == 0) return {};
    // A tiny bias towards the diagonal makes the identity win every tie, so that a batch of
    // identical parts in their true places is never shuffled by rounding.
    std::vector<double> cost(cost_in);
    double scale = 0.0;
    for (double c : cost) scale = std::max(scale, std::abs(c));
    const double bias = (scale > 0 ? scale : 1.0) * 1e-9;
    for (int i = 0; i < n; ++i) cost[static_cast<std::size_t>(i) * n + i] -= bias;
    const auto at = [&](int row, int col) {  // 1-based, as the potentials
        return cost[static_cast<std::size_t>(row - 1) * n + (col - 1)];
    };

    // Shortest augmenting paths with row/column potentials u, v (1-based, column 0 is virtual).
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0), minv(n + 1);
    std::vector<int> p(n + 1, 0), way(n + 1, 0);
    std::vector<char> used(n + 1);
    for (int i = 1; i <= n; ++i) {
        p[0] = i;
        int j0 = 0;
        std::fill(minv.begin(), minv.end(), inf);
        std::fill(used.begin(), used.end(), char(0));
        do {
            used[j0] = 1;
            const int i0 = p[j0];
            double delta = inf;
            int j1 = 0;
            for (int j = 1; j <= n; ++j) {
                if (used[j]) continue;
                const double cur = at(i0, j) - u[i0] - v[j];
                if (cur < minv[j]) {
                    minv[j] = cur;
                    way[j] = j0;
                }
                if (minv[j] < delta) {
                    delta = minv[j];
                    j1 = j;
                }
            }
            for (int j = 0; j <= n; ++j) {
                if (used[j]) {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
        } while (p[j0] != 0);
        do {
            const int j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
        } while (j0 != 0);
        if (std::isfinite(budget) && i < n) {
            // The matching of rows 1..i is the cheapest of those rows (each augmentation keeps
            // it so); with costs >= 0 the whole assignment's restriction to them is one of them,
            // so the whole costs at least this much, less the bias the other rows may take.
            double partial = 0.0;
            for (int j = 1; j <= n; ++j)
                if (p[j] != 0) partial += at(p[j], j);
            if (partial - double(n) * bias > budget) return {};
        }
    }
    std::vector<int> assignment(n, -1);
    for (int j = 1; j <= n; ++j)
        if (p[j] != 0) assignment[p[j] - 1] = j - 1;
    return assignment;
}

}  // namespace partasm::model
