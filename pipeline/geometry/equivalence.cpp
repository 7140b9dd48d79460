// Geometric-equivalence classes (docs/geometry.md, "Equivalence classes").
#include "pipeline/geometry/equivalence.h"

#include <algorithm>
#include <numeric>

namespace partasm::pipeline {

namespace {

int find_root(std::vector<int>& parent, int x) {
    while (parent[std::size_t(x)] != x) {
        parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
        x = parent[std::size_t(x)];
    }
    return x;
}

}  // namespace

std::vector<int> find_equivalence_classes(const std::vector<Eigen::Vector3d>& extents,
                                          const EquivalenceOptions& options) {
    const int n = static_cast<int>(extents.size());
    std::vector<Eigen::Vector3d> e = extents;
    if (options.sort_extents)
        for (auto& v : e) std::sort(v.data(), v.data() + 3, std::greater<double>());
    std::vector<int> parent(static_cast<std::size_t>(n));
    std::iota(parent.begin(), parent.end(), 0);
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
            const double mean_norm = 0.5 * (e[std::size_t(i)].norm() + e[std::size_t(j)].norm());
            const double diff = (e[std::size_t(i)] - e[std::size_t(j)]).norm();
            const bool same = mean_norm > 0 ? diff / mean_norm < options.threshold : diff == 0;
            if (same) {
                const int a = find_root(parent, i), b = find_root(parent, j);
                if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
            }
        }
    std::vector<int> id(static_cast<std::size_t>(n), -1), root_id(static_cast<std::size_t>(n), -1);
    int next = 0;
    for (int i = 0; i < n; ++i) {
        const int r = find_root(parent, i);
        if (root_id[std::size_t(r)] < 0) root_id[std::size_t(r)] = next++;
        id[std::size_t(i)] = root_id[std::size_t(r)];
    }
    return id;
}

}  // namespace partasm::pipeline
