#include "pipeline/geometry/cloud_chamfer.h"

#include <algorithm>
#include <limits>
#include <vector>

namespace partasm::pipeline {
namespace {

// A cloud as three coordinate arrays (structure of arrays), so that the inner loops run over
// contiguous floats.
struct Soa {
    std::vector<float> x, y, z;
    void assign(const Eigen::MatrixX3f& m) {
        const auto n = std::size_t(m.rows());
        x.resize(n);
        y.resize(n);
        z.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            x[i] = m(Eigen::Index(i), 0);
            y[i] = m(Eigen::Index(i), 1);
            z[i] = m(Eigen::Index(i), 2);
        }
    }
};

// best[i] = min(best[i], squared distance from query i to each of the m candidates). The inner
// loop runs over the queries (compare + blend, no reduction), so it vectorises. Compiled three
// times and chosen at load time from the CPU's own flags (AVX-512, AVX2, baseline x86-64); this
// file is compiled without contraction (pipeline/CMakeLists.txt), so every clone computes the
// same roundings as the others and as Eigen's (b - a).squaredNorm() of a row of three, whose
// unrolled sum is dx dx + (dy dy + dz dz).
__attribute__((target_clones("avx512f", "avx2", "default"))) void nearest_squared(
    const float* qx, const float* qy, const float* qz, std::size_t n, const float* px,
    const float* py, const float* pz, std::size_t m, float* best) {
    for (std::size_t j = 0; j < m; ++j) {
        const float x = px[j], y = py[j], z = pz[j];
        for (std::size_t i = 0; i < n; ++i) {
            const float dx = x - qx[i], dy = y - qy[i], dz = z - qz[i];
            const float d = dx * dx + (dy * dy + dz * dz);
            best[i] = d < best[i] ? d : best[i];
        }
    }
}

// The nearest squared distance from each point of `q` to `p`, into `best`.
void nearest(const Soa& q, const Soa& p, std::vector<float>& best) {
    best.assign(q.x.size(), std::numeric_limits<float>::infinity());
    nearest_squared(q.x.data(), q.y.data(), q.z.data(), q.x.size(), p.x.data(), p.y.data(),
                    p.z.data(), p.x.size(), best.data());
}

}  // namespace

double cloud_chamfer(const Eigen::MatrixX3f& a, const Eigen::MatrixX3f& b) {
    thread_local Soa sa, sb;
    thread_local std::vector<float> best;
    sa.assign(a);
    sb.assign(b);
    // The sums in point order, in double, as before the kernel.
    double ab = 0.0, ba = 0.0;
    nearest(sa, sb, best);
    for (float d : best) ab += double(d);
    nearest(sb, sa, best);
    for (float d : best) ba += double(d);
    return ab / double(a.rows()) + ba / double(b.rows());
}

float cloud_gap_squared(const Eigen::MatrixX3f& a, const Eigen::MatrixX3f& b) {
    float gap = std::numeric_limits<float>::infinity();
    if (b.rows() == 0) return gap;
    thread_local Soa sa, sb;
    thread_local std::vector<float> best;
    sa.assign(a);
    sb.assign(b);
    nearest(sa, sb, best);
    for (float d : best) gap = std::min(gap, d);
    return gap;
}

}  // namespace partasm::pipeline
