// pipeline/geometry/axis_rotations.h: the 24 axis-aligned rotations.
#include "pipeline/geometry/axis_rotations.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

namespace partasm::pipeline {
namespace {

TEST(AxisRotations, TwentyFourDistinctRotationsIdentityFirst) {
    const std::vector<Eigen::Matrix3d>& r = axis_rotations();
    ASSERT_EQ(r.size(), 24u);
    EXPECT_TRUE(r[0].isIdentity());
    for (std::size_t i = 0; i < r.size(); ++i) {
        EXPECT_NEAR(r[i].determinant(), 1.0, 1e-12) << i;
        EXPECT_TRUE((r[i] * r[i].transpose()).isIdentity(1e-12)) << i;
        EXPECT_EQ(r[i].cwiseAbs().sum(), 3.0) << i;  // one +-1 per row
        for (std::size_t j = 0; j < i; ++j) EXPECT_FALSE(r[i].isApprox(r[j])) << i << " " << j;
    }
    EXPECT_EQ(&axis_rotations(), &r);  // made once
}

}  // namespace
}  // namespace partasm::pipeline
