// pipeline/geometry/cloud_chamfer.h: the symmetric Chamfer distance of two small clouds, and
// their gap.
#include "pipeline/geometry/cloud_chamfer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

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

TEST(CloudChamfer, TheKernelGivesTheBruteForceScansValuesExactly) {
    // The SoA kernel (whichever instruction set this CPU picks) against Eigen's row-by-row scan,
    // bit for bit: every squared distance is dx dx + (dy dy + dz dz) in float (Eigen's unrolled
    // sum), the sums in point order in double. Sizes around the vector widths.
    const auto scan_chamfer = [](const Eigen::MatrixX3f& a, const Eigen::MatrixX3f& b) {
        double ab = 0.0, ba = 0.0;
        for (Eigen::Index i = 0; i < a.rows(); ++i)
            ab += double((b.rowwise() - a.row(i)).rowwise().squaredNorm().minCoeff());
        for (Eigen::Index i = 0; i < b.rows(); ++i)
            ba += double((a.rowwise() - b.row(i)).rowwise().squaredNorm().minCoeff());
        return ab / double(a.rows()) + ba / double(b.rows());
    };
    const auto scan_gap = [](const Eigen::MatrixX3f& a, const Eigen::MatrixX3f& b) {
        float gap = std::numeric_limits<float>::infinity();
        for (Eigen::Index i = 0; i < a.rows(); ++i)
            gap = std::min(gap, (b.rowwise() - a.row(i)).rowwise().squaredNorm().minCoeff());
        return gap;
    };
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-0.7f, 0.7f);
    for (const int n : {1, 3, 7, 8, 15, 16, 17, 32, 33, 64})
        for (const int m : {1, 16, 31, 32, 100}) {
            Eigen::MatrixX3f a(n, 3), b(m, 3);
            for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = u(rng);
            for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = u(rng) * 1.3f + 0.1f;
            EXPECT_EQ(cloud_chamfer(a, b), scan_chamfer(a, b)) << n << " x " << m;
            EXPECT_EQ(cloud_chamfer(b, a), scan_chamfer(b, a)) << m << " x " << n;
            EXPECT_EQ(cloud_gap_squared(a, b), scan_gap(a, b)) << n << " x " << m;
        }
}

}  // namespace
}  // namespace partasm::pipeline
