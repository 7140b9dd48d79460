#include "model/matching.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/error.h"

namespace partasm::model {

std::vector<int> solve_assignment(const std::vector<double>& cost_in, int n) {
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

    // Shortest augmenting paths with row/column potentials u, v (1-based, column 0 is virtual).
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
    std::vector<int> p(n + 1, 0), way(n + 1, 0);
    for (int i = 1; i <= n; ++i) {
        p[0] = i;
        int j0 = 0;
        std::vector<double> minv(n + 1, inf);
        std::vector<char> used(n + 1, 0);
        do {
            used[j0] = 1;
            const int i0 = p[j0];
            double delta = inf;
            int j1 = 0;
            for (int j = 1; j <= n; ++j) {
                if (used[j]) continue;
                const double cur = cost[static_cast<std::size_t>(i0 - 1) * n + (j - 1)] - u[i0] - v[j];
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
    }
    std::vector<int> assignment(n, -1);
    for (int j = 1; j <= n; ++j)
        if (p[j] != 0) assignment[p[j] - 1] = j - 1;
    return assignment;
}

}  // namespace partasm::model

// ---- tensors: matching predictions to ground-truth slots ---------------------------------------

#include "model/nn.h"

namespace partasm::model {

torch::Tensor match_assignment(const torch::Tensor& pred, const torch::Tensor& gt, const torch::Tensor& points,
                               const torch::Tensor& equivalence, const torch::Tensor& mask, int match_points) {
    torch::NoGradGuard no_grad;
    const std::int64_t B = pred.size(0), P = pred.size(1);
    torch::Tensor perm = torch::arange(P, torch::kInt64).unsqueeze(0).repeat({B, 1});
    const torch::Tensor eq = equivalence.to(torch::kCPU);
    const torch::Tensor mk = mask.to(torch::kCPU);
    auto eqa = eq.accessor<std::int64_t, 2>();
    auto mka = mk.accessor<bool, 2>();

    struct Group {
        std::int64_t row;
        std::vector<std::int64_t> members;
    };
    std::vector<Group> groups;
    std::vector<std::int64_t> pair_row, pair_i, pair_j;
    for (std::int64_t b = 0; b < B; ++b) {
        std::vector<std::vector<std::int64_t>> by_class;
        for (std::int64_t i = 0; i < P; ++i) {
            if (!mka[b][i] || eqa[b][i] < 0) continue;
            const auto k = static_cast<std::size_t>(eqa[b][i]);
            if (by_class.size() <= k) by_class.resize(k + 1);
            by_class[k].push_back(i);
        }
        for (auto& members : by_class) {
            if (members.size() < 2) continue;
            for (std::int64_t i : members)
                for (std::int64_t j : members) {
                    pair_row.push_back(b);
                    pair_i.push_back(i);
                    pair_j.push_back(j);
                }
            groups.push_back({b, std::move(members)});
        }
    }
    if (groups.empty()) return perm.to(pred.device());

    const auto dev = pred.device();
    const auto opts = torch::TensorOptions().dtype(torch::kInt64);
    const torch::Tensor r = torch::tensor(pair_row, opts).to(dev);
    const torch::Tensor pi = torch::tensor(pair_i, opts).to(dev);
    const torch::Tensor pj = torch::tensor(pair_j, opts).to(dev);
    const std::int64_t k = std::min<std::int64_t>(match_points, points.size(2));
    const torch::Tensor pts = points.narrow(2, 0, k);
    using torch::indexing::Slice;
    const torch::Tensor a = transform_points(pred.index({r, pi}), pts.index({r, pi}));
    const torch::Tensor c = transform_points(gt.index({r, pj}), pts.index({r, pj}));
    const torch::Tensor cost = chamfer_distance(a, c).to(torch::kCPU).to(torch::kFloat64).contiguous();
    const double* cp = cost.data_ptr<double>();

    auto pa = perm.accessor<std::int64_t, 2>();
    std::size_t offset = 0;
    for (const Group& g : groups) {
        const int n = static_cast<int>(g.members.size());
        std::vector<double> m(cp + offset, cp + offset + static_cast<std::size_t>(n) * n);
        offset += static_cast<std::size_t>(n) * n;
        const std::vector<int> assign = solve_assignment(m, n);
        for (int i = 0; i < n; ++i) pa[g.row][g.members[i]] = g.members[assign[i]];
    }
    return perm.to(dev);
}

torch::Tensor gather_slots(const torch::Tensor& gt, const torch::Tensor& perm) {
    return gt.gather(1, perm.unsqueeze(-1).expand({-1, -1, gt.size(-1)}));
}

torch::Tensor scatter_slots(const torch::Tensor& pred, const torch::Tensor& perm) {
    return torch::zeros_like(pred).scatter(1, perm.unsqueeze(-1).expand({-1, -1, pred.size(-1)}), pred);
}

}  // namespace partasm::model
