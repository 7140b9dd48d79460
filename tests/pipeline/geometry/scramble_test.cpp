#include "pipeline/geometry/scramble.h"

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
        EXPECT_MATRIX_NEAR(k.kit_to_assembled[i] * k.kit.parts[i].transform, s.parts[i].transform,
                           1e-12);
        EXPECT_TRUE(k.kit.parts[i].mesh.positions == s.parts[i].mesh.positions);
        EXPECT_GT((k.kit.parts[i].transform - s.parts[i].transform).norm(), 1e-3)
            << "part " << i << " did not move";
    }
}

TEST(Scramble, DeterministicPerSeed) {
    const io::Scene s = test::make_box_chair_scene();
    const auto a = pipeline::scramble_scene(s, 5), b = pipeline::scramble_scene(s, 5),
               c = pipeline::scramble_scene(s, 6);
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

// --shuffle-order: the same parts, moved alike, in another (seeded) order; the truth
// transforms travel with their parts.
TEST(Scramble, ShuffledOrderKeepsEachPartsMotion) {
    const io::Scene s = test::make_box_chair_scene();
    const auto plain = pipeline::scramble_scene(s, 4);
    pipeline::ScrambleOptions o;
    o.shuffle_order = true;
    const auto k = pipeline::scramble_scene(s, 4, o);
    ASSERT_EQ(k.kit.parts.size(), s.parts.size());
    bool moved = false;
    for (std::size_t i = 0; i < k.kit.parts.size(); ++i) {
        const int j = s.find_part(k.kit.parts[i].name);
        ASSERT_GE(j, 0);
        moved |= j != int(i);
        EXPECT_TRUE(k.kit_to_assembled[i] == plain.kit_to_assembled[std::size_t(j)]);
        EXPECT_TRUE(k.kit.parts[i].transform == plain.kit.parts[std::size_t(j)].transform);
    }
    EXPECT_TRUE(moved) << "seed 4 should reorder " << s.parts.size() << " parts";
    const auto again = pipeline::scramble_scene(s, 4, o);
    for (std::size_t i = 0; i < k.kit.parts.size(); ++i)
        EXPECT_EQ(again.kit.parts[i].name, k.kit.parts[i].name);
}

}  // namespace
}  // namespace partasm
