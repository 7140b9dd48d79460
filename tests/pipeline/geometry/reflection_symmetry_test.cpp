#include "pipeline/geometry/reflection_symmetry.h"

#include <gtest/gtest.h>

#include <random>

namespace partasm::pipeline {
namespace {

/// n random points on the surface of an axis-aligned box centred at the origin.
io::PointMatrix box_points(const Eigen::Vector3f& size, int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    std::uniform_int_distribution<int> face(0, 5);
    io::PointMatrix p(n, 3);
    for (int i = 0; i < n; ++i) {
        Eigen::Vector3f x(u(rng), u(rng), u(rng));
        const int f = face(rng);
        x[f / 2] = f % 2 ? 0.5f : -0.5f;
        p.row(i) = x.cwiseProduct(size).transpose();
    }
    return p;
}

TEST(ReflectionSymmetry, ABoxIsSymmetricInEveryAxisAndAnLBracketNotAcrossItsCorner) {
    const io::PointMatrix box = box_points({0.4f, 0.1f, 0.2f}, 1000, 1);
    EXPECT_EQ(reflection_symmetry(box), (std::array<bool, 3>{true, true, true}));
    // An L: the box plus a second box standing on its +x end. Mirroring x or y moves the
    // upright to the other side; mirroring z (the L's depth) keeps it.
    io::PointMatrix l(1600, 3);
    l.topRows(1000) = box;
    io::PointMatrix up = box_points({0.1f, 0.3f, 0.2f}, 600, 2);
    up.col(0).array() += 0.15f;
    up.col(1).array() += 0.2f;
    l.bottomRows(600) = up;
    l.col(0).array() -= l.col(0).mean();
    l.col(1).array() -= l.col(1).mean();
    EXPECT_EQ(reflection_symmetry(l), (std::array<bool, 3>{false, false, true}));
    EXPECT_EQ(reflection_symmetry(io::PointMatrix(0, 3)), (std::array<bool, 3>{true, true, true}));
}

}  // namespace
}  // namespace partasm::pipeline
