#include "pipeline/geometry/cloud_chamfer.h"

#include <algorithm>
#include <limits>

namespace partasm::pipeline {

double cloud_chamfer(const Eigen::MatrixX3f& a, const Eigen::MatrixX3f& b) {
    double ab = 0.0, ba = 0.0;
    for (Eigen::Index i = 0; i < a.rows(); ++i)
        ab += double((b.rowwise() - a.row(i)).rowwise().squaredNorm().minCoeff());
    for (Eigen::Index i = 0; i < b.rows(); ++i)
        ba += double((a.rowwise() - b.row(i)).rowwise().squaredNorm().minCoeff());
    return ab / double(a.rows()) + ba / double(b.rows());
}

float cloud_gap_squared(const Eigen::MatrixX3f& a, const Eigen::MatrixX3f& b) {
    float gap = std::numeric_limits<float>::infinity();
    if (b.rows() == 0) return gap;
    for (Eigen::Index i = 0; i < a.rows(); ++i)
        gap = std::min(gap, (b.rowwise() - a.row(i)).rowwise().squaredNorm().minCoeff());
    return gap;
}

}  // namespace partasm::pipeline
