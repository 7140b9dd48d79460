#include "pipeline/farthest_point_sampling.h"

#include <limits>

#include "io/error.h"

namespace partasm::pipeline {

std::vector<int> farthest_point_sampling(const io::MatrixX3f& points, int count) {
    const Eigen::Index n = points.rows();
    PARTASM_ASSERT(count >= 0 && count <= n, "farthest_point_sampling: count out of range");
    std::vector<int> picked;
    picked.reserve(static_cast<std::size_t>(count));
    if (count == 0) return picked;

    const Eigen::RowVector3f centroid = points.colwise().mean();
    // Squared distance of every point to the picked set (float: the points are float).
    std::vector<float> dist(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) dist[std::size_t(i)] = (points.row(i) - centroid).squaredNorm();

    const auto un = static_cast<std::size_t>(n);
    std::vector<float> xs(un), ys(un), zs(un);
    for (Eigen::Index i = 0; i < n; ++i) {
        xs[std::size_t(i)] = points(i, 0);
        ys[std::size_t(i)] = points(i, 1);
        zs[std::size_t(i)] = points(i, 2);
    }
    auto argmax = [&] {
        // Strict > keeps the lowest index on ties.
        std::size_t best = 0;
        float best_d = -1.0f;
        for (std::size_t i = 0; i < dist.size(); ++i)
            if (dist[i] > best_d) {
                best_d = dist[i];
                best = i;
            }
        return best;
    };

    std::size_t next = argmax();
    for (std::size_t i = 0; i < dist.size(); ++i) dist[i] = std::numeric_limits<float>::max();
    for (int k = 0; k < count; ++k) {
        picked.push_back(int(next));
        const float px = xs[next], py = ys[next], pz = zs[next];
        // Plain arrays so that the compiler vectorises the update.
        float* d = dist.data();
        const float* x = xs.data();
        const float* y = ys.data();
        const float* z = zs.data();
        const std::size_t m = dist.size();
        for (std::size_t i = 0; i < m; ++i) {
            const float dx = x[i] - px, dy = y[i] - py, dz = z[i] - pz;
            const float dd = dx * dx + dy * dy + dz * dz;
            d[i] = dd < d[i] ? dd : d[i];
        }
        d[next] = -1.0f;  // never picked twice, even among duplicate points
        next = argmax();
    }
    return picked;
}

}  // namespace partasm::pipeline
