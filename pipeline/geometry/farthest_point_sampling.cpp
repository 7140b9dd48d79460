// Farthest-point sampling, exact and pruned (docs/geometry.md, "Surface sampling").
//
// The points are split into spatial buckets of at most kBucket points (a median k-d split).
// Each bucket keeps its bounding box and the largest distance-to-the-picked-set among its
// points. A new pick q can only lower the distance of a point p when |p - q|^2 < d(p), so a
// bucket whose box is at least its largest distance away from q is skipped: late in the
// sampling, when distances are small, a pick touches only the buckets around it. The picks are
// exactly those of the plain O(N * count) scan: the skipped updates would not have changed
// anything (the box distance is computed with the same float operations as the point
// distances, so rounding can only make it smaller), and ties go to the lowest input index.
#include "pipeline/geometry/farthest_point_sampling.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>

#include "io/error.h"

namespace partasm::pipeline {

namespace {

constexpr std::size_t kBucket = 64;  // points per bucket at most (before padding)
using F4 = float __attribute__((vector_size(16)));
using I4 = std::int32_t __attribute__((vector_size(16)));

struct Bucket {
    std::array<float, 3> lo{}, hi{};
    std::size_t begin = 0, end = 0;  // slots, a multiple of 4 apart
    float best_d = -1.0f;            // largest distance in the bucket
    std::int32_t best_i = 0;         // its input index (lowest on ties)
};

// (d, i) beats (best_d, best_i): larger distance, or equal distance and lower index.
inline bool beats(float d, std::int32_t i, float best_d, std::int32_t best_i) {
    return d > best_d || (d == best_d && i < best_i);
}

// Splits order[begin, end) at the median of its box's longest axis until at most kBucket
// remain; appends the leaves in order. Ties in the coordinate go by index (deterministic).
// coords[a] is the array of coordinate a of every point.
void split(const std::array<std::vector<float>, 3>& coords, std::vector<std::int32_t>& order,
           std::size_t begin, std::size_t end,
           std::vector<std::pair<std::size_t, std::size_t>>& leaves) {
    if (end - begin <= kBucket) {
        leaves.emplace_back(begin, end);
        return;
    }
    int axis = 0;
    float widest = -1.0f;
    for (int a = 0; a < 3; ++a) {
        const float* c = coords[std::size_t(a)].data();
        float lo = c[order[begin]], hi = lo;
        for (std::size_t k = begin + 1; k < end; ++k) {
            const float v = c[order[k]];
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        if (hi - lo > widest) {
            widest = hi - lo;
            axis = a;
        }
    }
    const float* c = coords[std::size_t(axis)].data();
    const std::size_t mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + std::ptrdiff_t(begin), order.begin() + std::ptrdiff_t(mid),
                     order.begin() + std::ptrdiff_t(end), [c](std::int32_t a, std::int32_t b) {
                         return c[a] < c[b] || (c[a] == c[b] && a < b);
                     });
    split(coords, order, begin, mid, leaves);
    split(coords, order, mid, end, leaves);
}

}  // namespace

std::vector<int> farthest_point_sampling(const io::MatrixX3f& points, int count) {
    const Eigen::Index n = points.rows();
    PARTASM_ASSERT(count >= 0 && count <= n, "farthest_point_sampling: count out of range");
    std::vector<int> picked;
    picked.reserve(static_cast<std::size_t>(count));
    if (count == 0) return picked;

    // First pick: the point farthest from the centroid (lowest index on ties).
    const Eigen::RowVector3f centroid = points.colwise().mean();
    std::size_t next = 0;
    {
        float best = -1.0f;
        for (Eigen::Index i = 0; i < n; ++i) {
            const float d = (points.row(i) - centroid).squaredNorm();
            if (d > best) {
                best = d;
                next = std::size_t(i);
            }
        }
    }

    // Buckets, their points in structure-of-arrays slots, each bucket padded to whole 4-wide
    // vectors with copies of its first point at distance -1 (never the farthest).
    std::vector<std::int32_t> order(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::int32_t(i);
    std::array<std::vector<float>, 3> coords;
    for (int a = 0; a < 3; ++a) {
        coords[std::size_t(a)].resize(order.size());
        for (Eigen::Index i = 0; i < n; ++i) coords[std::size_t(a)][std::size_t(i)] = points(i, a);
    }
    std::vector<std::pair<std::size_t, std::size_t>> leaves;
    split(coords, order, 0, order.size(), leaves);
    std::vector<Bucket> buckets(leaves.size());
    std::vector<float> xs, ys, zs, dist;
    std::vector<std::int32_t> index;
    std::vector<std::size_t> slot_of(static_cast<std::size_t>(n));
    for (std::size_t b = 0; b < leaves.size(); ++b) {
        Bucket& bk = buckets[b];
        bk.begin = xs.size();
        const auto [first, last] = leaves[b];
        const std::size_t padded = (last - first + 3) / 4 * 4;
        for (std::size_t k = 0; k < padded; ++k) {
            const bool real = first + k < last;
            const std::int32_t i = order[real ? first + k : first];
            for (int a = 0; a < 3; ++a) {
                const float v = coords[std::size_t(a)][std::size_t(i)];
                (a == 0 ? xs : a == 1 ? ys : zs).push_back(v);
                if (k == 0 || v < bk.lo[std::size_t(a)]) bk.lo[std::size_t(a)] = v;
                if (k == 0 || v > bk.hi[std::size_t(a)]) bk.hi[std::size_t(a)] = v;
            }
            dist.push_back(real ? std::numeric_limits<float>::max() : -1.0f);
            index.push_back(real ? i : std::numeric_limits<std::int32_t>::max());
            if (real) slot_of[std::size_t(i)] = xs.size() - 1;
        }
        bk.end = xs.size();
        bk.best_d = std::numeric_limits<float>::max();
    }

    const I4 none{
        std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::max(),
        std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::max()};
    for (int k = 0; k < count; ++k) {
        picked.push_back(int(next));
        const std::size_t s = slot_of[next];
        const float px = xs[s], py = ys[s], pz = zs[s];
        dist[s] = -1.0f;  // never picked twice, even among duplicate points
        float best_d = -2.0f;
        std::int32_t best_i = std::numeric_limits<std::int32_t>::max();
        for (Bucket& bk : buckets) {
            const bool own = s >= bk.begin && s < bk.end;
            if (!own) {
                // Same operations, in the same order, as the point distances below.
                const float gx = std::max(std::max(bk.lo[0] - px, px - bk.hi[0]), 0.0f);
                const float gy = std::max(std::max(bk.lo[1] - py, py - bk.hi[1]), 0.0f);
                const float gz = std::max(std::max(bk.lo[2] - pz, pz - bk.hi[2]), 0.0f);
                const float box_d = gx * gx + gy * gy + gz * gz;
                if (box_d >= bk.best_d) {
                    if (beats(bk.best_d, bk.best_i, best_d, best_i)) {
                        best_d = bk.best_d;
                        best_i = bk.best_i;
                    }
                    continue;
                }
            }
            F4 lane_d{-2.0f, -2.0f, -2.0f, -2.0f};
            I4 lane_i = none;
            for (std::size_t o = bk.begin; o < bk.end; o += 4) {
                F4 xv, yv, zv, dv;
                I4 iv;
                std::memcpy(&xv, xs.data() + o, sizeof xv);
                std::memcpy(&yv, ys.data() + o, sizeof yv);
                std::memcpy(&zv, zs.data() + o, sizeof zv);
                std::memcpy(&dv, dist.data() + o, sizeof dv);
                std::memcpy(&iv, index.data() + o, sizeof iv);
                const F4 dx = xv - px, dy = yv - py, dz = zv - pz;
                const F4 dd = dx * dx + dy * dy + dz * dz;
                const F4 nd = dd < dv ? dd : dv;
                std::memcpy(dist.data() + o, &nd, sizeof nd);
                // Slots are not in index order: ties compare the input indices.
                const I4 better = (nd > lane_d) | ((nd == lane_d) & (iv < lane_i));
                lane_d = better ? nd : lane_d;
                lane_i = better ? iv : lane_i;
            }
            bk.best_d = -2.0f;
            bk.best_i = std::numeric_limits<std::int32_t>::max();
            for (int l = 0; l < 4; ++l)
                if (beats(lane_d[l], lane_i[l], bk.best_d, bk.best_i)) {
                    bk.best_d = lane_d[l];
                    bk.best_i = lane_i[l];
                }
            if (beats(bk.best_d, bk.best_i, best_d, best_i)) {
                best_d = bk.best_d;
                best_i = bk.best_i;
            }
        }
        next = std::size_t(best_i);
    }
    return picked;
}

}  // namespace partasm::pipeline
