// Mirror symmetries of a canonical part cloud by brute-force nearest neighbours (n <= a few
// thousand points, 3 axes: 3 x 10^6 point pairs, a few milliseconds, per part at DGL-Net's 1000
// points; only `preprocess --format dgl` calls it).
#include "pipeline/geometry/reflection_symmetry.h"

#include <algorithm>
#include <limits>
#include <vector>

namespace partasm::pipeline {

namespace {

/// The squared-distance Chamfer distance between p and its mirror image m (coordinate `axis`
/// negated): mean_a min_b |a - m_b|^2 + mean_b min_a |m_b - a|^2.
double mirror_chamfer(const io::PointMatrix& p, int axis) {
    const Eigen::Index n = p.rows();
    io::PointMatrix m = p;
    m.col(axis) *= -1.0f;
    std::vector<float> to_p(static_cast<std::size_t>(n), std::numeric_limits<float>::max());
    double sum = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
        float best = std::numeric_limits<float>::max();
        for (Eigen::Index j = 0; j < n; ++j) {
            const float d = (p.row(i) - m.row(j)).squaredNorm();
            best = std::min(best, d);
            auto& t = to_p[static_cast<std::size_t>(j)];
            t = std::min(t, d);
        }
        sum += best;
    }
    double back = 0;
    for (float t : to_p) back += t;
    return (sum + back) / double(n);
}

}  // namespace

std::array<bool, 3> reflection_symmetry(const io::PointMatrix& points) {
    std::array<bool, 3> out{true, true, true};
    if (points.rows() == 0) return out;
    const Eigen::RowVector3f lo = points.colwise().minCoeff(), hi = points.colwise().maxCoeff();
    const double diagonal = (hi - lo).norm();
    const double limit = (kReflectionTolerance * diagonal) * (kReflectionTolerance * diagonal);
    for (int axis = 0; axis < 3; ++axis) out[axis] = mirror_chamfer(points, axis) < limit;
    return out;
}

}  // namespace partasm::pipeline
