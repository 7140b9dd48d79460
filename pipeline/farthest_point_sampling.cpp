#include "pipeline/farthest_point_sampling.h"

#include <cstdint>
#include <cstring>
#include <limits>

#include "io/error.h"

namespace partasm::pipeline {

namespace {
constexpr std::size_t kLanes = 16;
using F4 = float __attribute__((vector_size(16)));
using I4 = std::int32_t __attribute__((vector_size(16)));
}  // namespace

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
    // Padded to whole lanes: padding points sit at the first pick with distance -1, so they
    // are never the farthest.
    const std::size_t m = dist.size();
    const std::size_t padded = (m + kLanes - 1) / kLanes * kLanes;
    const float fx = xs[next], fy = ys[next], fz = zs[next];
    xs.resize(padded, fx);
    ys.resize(padded, fy);
    zs.resize(padded, fz);
    dist.resize(padded, -1.0f);
    for (int k = 0; k < count; ++k) {
        picked.push_back(int(next));
        const float px = xs[next], py = ys[next], pz = zs[next];
        dist[next] = -1.0f;  // never picked twice, even among duplicate points
        // One pass: update each distance to the picked set and track the farthest point per
        // lane (strict >, so the lowest index of a lane wins ties), 16 lanes as four 4-wide
        // vectors (GCC/Clang vector extensions: SSE2 on any x86-64, NEON on ARM).
        float* d = dist.data();
        const float* x = xs.data();
        const float* y = ys.data();
        const float* z = zs.data();
        F4 lane_best[4];
        I4 lane_index[4];
        for (int u = 0; u < 4; ++u) {
            lane_best[u] = F4{-2.0f, -2.0f, -2.0f, -2.0f};
            lane_index[u] = I4{0, 0, 0, 0};
        }
        const I4 iota{0, 1, 2, 3};
        for (std::size_t i = 0; i < padded; i += kLanes)
            for (int u = 0; u < 4; ++u) {
                const std::size_t o = i + 4 * std::size_t(u);
                F4 xv, yv, zv, dv;
                std::memcpy(&xv, x + o, sizeof xv);
                std::memcpy(&yv, y + o, sizeof yv);
                std::memcpy(&zv, z + o, sizeof zv);
                std::memcpy(&dv, d + o, sizeof dv);
                const F4 dx = xv - px, dy = yv - py, dz = zv - pz;
                const F4 dd = dx * dx + dy * dy + dz * dz;
                const F4 nd = dd < dv ? dd : dv;
                std::memcpy(d + o, &nd, sizeof nd);
                const I4 better = nd > lane_best[u];
                lane_best[u] = better ? nd : lane_best[u];
                lane_index[u] = better ? iota + std::int32_t(o) : lane_index[u];
            }
        // Across lanes: the largest distance, lowest index on ties (the same pick as a scan).
        float best_d = -3.0f;
        std::int32_t best_i = 0;
        for (int u = 0; u < 4; ++u)
            for (int l = 0; l < 4; ++l)
                if (lane_best[u][l] > best_d || (lane_best[u][l] == best_d && lane_index[u][l] < best_i)) {
                    best_d = lane_best[u][l];
                    best_i = lane_index[u][l];
                }
        next = std::size_t(best_i);
    }
    return picked;
}

}  // namespace partasm::pipeline
