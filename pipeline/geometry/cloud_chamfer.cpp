#include "pipeline/geometry/cloud_chamfer.h"

namespace partasm::pipeline {

double cloud_chamfer(const Eigen::MatrixX3f& a, const Eigen::MatrixX3f& b) {
    double ab = 0.0, ba = 0.0;
    for (Eigen::Index i = 0; i < a.rows(); ++i)
        ab += double((b.rowwise() - a.row(i)).rowwise().squaredNorm().minCoeff());
    for (Eigen::Index i = 0; i < b.rows(); ++i)
        ba += double((a.rowwise() - b.row(i)).rowwise().squaredNorm().minCoeff());
    return ab / double(a.rows()) + ba / double(b.rows());
}

}  // namespace partasm::pipeline
