#include "pipeline/geometry/axis_rotations.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>

namespace partasm::pipeline {

const std::vector<Eigen::Matrix3d>& axis_rotations() {
    static const std::vector<Eigen::Matrix3d> rotations = [] {
        std::vector<Eigen::Matrix3d> out;
        std::array<int, 3> perm = {0, 1, 2};
        do {
            for (int signs = 0; signs < 8; ++signs) {
                Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
                for (int r = 0; r < 3; ++r)
                    m(r, perm[std::size_t(r)]) = (signs >> r & 1) ? -1.0 : 1.0;
                if (m.determinant() > 0) out.push_back(m);
            }
        } while (std::next_permutation(perm.begin(), perm.end()));
        return out;
    }();
    return rotations;
}

}  // namespace partasm::pipeline
