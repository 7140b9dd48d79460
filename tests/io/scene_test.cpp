#include "io/scene.h"

#include <gtest/gtest.h>

#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

TEST(Scene, WorldBoundsApplyTransforms) {
    const io::Scene s = test::make_chair_scene();
    const io::Bounds b = io::world_bounds(s);
    EXPECT_NEAR(b.min.y(), 0.0, 1e-6);
    EXPECT_NEAR(b.max.y(), 0.95, 1e-6);
    EXPECT_NEAR(b.size().x(), 0.44, 1e-6);
    EXPECT_EQ(s.find_part("seat"), 4);
    EXPECT_EQ(s.find_part("nope"), -1);
    EXPECT_EQ(s.triangle_count(), 72u);
}

TEST(Scene, AppendPartMeshTransformsAndKeepsMaterialRanges) {
    io::Part a, b;
    a.mesh = test::make_box({1, 1, 1});
    a.set_material(0);
    b.mesh = test::make_box({1, 1, 1});
    b.set_material(1);
    io::append_part_mesh(a, b, test::make_transform({0, 0, 1}, 0.5 * 3.14159265358979, {5, 0, 0}));
    ASSERT_EQ(a.mesh.triangle_count(), 24u);
    ASSERT_EQ(a.materials.size(), 2u);
    EXPECT_EQ(a.materials[1].first_triangle, 12u);
    EXPECT_NEAR(io::world_bounds(a).max.x(), 5.5, 1e-5);
    EXPECT_EQ(a.mesh.normals.rows(), 48);
    // A normal of the rotated copy is rotated too: +x face normal -> +y.
    EXPECT_NEAR(a.mesh.normals(24 + 4, 1), 1.0f, 1e-5);
}

TEST(Scene, ComputedNormalsPointOutwardOnBox) {
    io::Mesh m = test::make_box({2, 2, 2});
    m.normals.resize(0, 3);
    io::compute_vertex_normals(m);
    for (Eigen::Index v = 0; v < m.positions.rows(); ++v)
        EXPECT_GT(m.normals.row(v).dot(m.positions.row(v)), 0.0f) << v;
}

}  // namespace
}  // namespace partasm
