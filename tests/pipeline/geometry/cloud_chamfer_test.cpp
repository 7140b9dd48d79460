// pipeline/geometry/cloud_chamfer.h: the symmetric Chamfer distance of two small clouds, and
// their gap.
#include "pipeline/geometry/cloud_chamfer.h"

#include <gtest/gtest.h>

#include <limits>

namespace partasm::pipeline {
namespace {

TEST(CloudChamfer, MeanSquaredNearestDistanceBothWays) {
    Eigen::MatrixX3f a(2, 3), b(3, 3);
    a << 0, 0, 0, 1, 0, 0;
    b << 0, 0, 0, 1, 0, 0, 0, 2, 0;
    EXPECT_DOUBLE_EQ(cloud_chamfer(a, a), 0.0);
    // a -> b: both points sit on b (0); b -> a: 0, 0 and 4 (the point at y = 2 is 2 from the
    // origin), mean 4 / 3.
    EXPECT_NEAR(cloud_chamfer(a, b), 4.0 / 3.0, 1e-12);
    EXPECT_NEAR(cloud_chamfer(b, a), 4.0 / 3.0, 1e-12);
    // A shift by 0.1 along x: every nearest distance is 0.1 (squared 0.01) both ways.
    Eigen::MatrixX3f s = a;
    s.col(0).array() += 0.1f;
    EXPECT_NEAR(cloud_chamfer(a, s), 0.02, 1e-6);
}

TEST(CloudChamfer, GapIsTheClosestPairsSquaredDistance) {
    Eigen::MatrixX3f a(2, 3), b(2, 3);
    a << 0, 0, 0, 1, 0, 0;
    b << 3, 0, 0, 1.5f, 0.5f, 0;  // nearest pair: (1, 0, 0) and (1.5, 0.5, 0)
    EXPECT_FLOAT_EQ(cloud_gap_squared(a, b), 0.5f);
    EXPECT_FLOAT_EQ(cloud_gap_squared(b, a), 0.5f);
    EXPECT_FLOAT_EQ(cloud_gap_squared(a, a), 0.0f);
    EXPECT_EQ(cloud_gap_squared(a, Eigen::MatrixX3f(0, 3)), std::numeric_limits<float>::infinity());
}

}  // namespace
}  // namespace partasm::pipeline
