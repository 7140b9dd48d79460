#include "pipeline/scramble.h"

#include <gtest/gtest.h>

#include "tests/pipeline/fixtures.h"

namespace partasm {
namespace {

void expect_rigid(const Eigen::Matrix4d& m) {
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
}

TEST(Scramble, TruthTransformsRestoreTheAssembly) {
    const io::Scene s = test::make_box_chair_scene();
    const pipeline::ScrambledScene k = pipeline::scramble_scene(s, 11);
    ASSERT_EQ(k.kit.parts.size(), s.parts.size());
    ASSERT_EQ(k.kit_to_assembled.size(), s.parts.size());
    for (std::size_t i = 0; i < s.parts.size(); ++i) {
        expect_rigid(k.kit_to_assembled[i]);
        EXPECT_MATRIX_NEAR(k.kit_to_assembled[i] * k.kit.parts[i].transform, s.parts[i].transform, 1e-12);
        EXPECT_TRUE(k.kit.parts[i].mesh.positions == s.parts[i].mesh.positions);
        EXPECT_GT((k.kit.parts[i].transform - s.parts[i].transform).norm(), 1e-3) << "part " << i << " did not move";
    }
}

TEST(Scramble, DeterministicPerSeed) {
    const io::Scene s = test::make_box_chair_scene();
    const auto a = pipeline::scramble_scene(s, 5), b = pipeline::scramble_scene(s, 5), c = pipeline::scramble_scene(s, 6);
    for (std::size_t i = 0; i < s.parts.size(); ++i) {
        EXPECT_TRUE(a.kit_to_assembled[i] == b.kit_to_assembled[i]);
        EXPECT_FALSE(a.kit_to_assembled[i] == c.kit_to_assembled[i]);
    }
}

TEST(Scramble, TranslationOnlyKeepsOrientation) {
    const io::Scene s = test::make_box_chair_scene();
    pipeline::ScrambleOptions o;
    o.rotate = false;
    const auto k = pipeline::scramble_scene(s, 2, o);
    for (std::size_t i = 0; i < s.parts.size(); ++i)
        EXPECT_TRUE((k.kit_to_assembled[i].topLeftCorner<3, 3>().isIdentity(1e-15)));
}

}  // namespace
}  // namespace partasm
