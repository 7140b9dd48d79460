#include "pipeline/geometry/normalization.h"

#include <gtest/gtest.h>

#include "io/error.h"
#include "pipeline/geometry/scramble.h"
#include "tests/pipeline/fixtures.h"

namespace partasm {
namespace {

io::Scene scaled(io::Scene s, double k) {
    for (io::Part& p : s.parts) {
        p.mesh.positions *= float(k);
        p.transform.topRightCorner<3, 1>() *= k;
    }
    return s;
}

TEST(Normalization, ScaleIsTheLargestCanonicalExtent) {
    const io::Scene chair = test::make_box_chair_scene();
    EXPECT_NEAR(pipeline::object_scale(chair), 0.5, 1e-6);
    EXPECT_THROW(pipeline::object_scale(std::vector<pipeline::CanonicalFrame>{}), Error);
}

// The scale must be computable from a kit: it is the same after every part moved rigidly.
TEST(Normalization, ScaleIgnoresRigidMotionsOfParts) {
    io::Scene s = test::make_box_chair_scene();
    s.parts[0].mesh = test::make_asymmetric_mesh();
    const double assembled = pipeline::object_scale(s);
    const pipeline::ScrambledScene kit = pipeline::scramble_scene(s, 3);
    EXPECT_NEAR(pipeline::object_scale(kit.kit), assembled, 1e-5 * assembled);
    // Moving the mesh data itself (not the node transform) changes nothing either.
    io::Scene moved = s;
    for (std::size_t i = 0; i < moved.parts.size(); ++i)
        moved.parts[i].mesh = test::transformed(moved.parts[i].mesh, test::random_rigid(i + 1));
    EXPECT_NEAR(pipeline::object_scale(moved), assembled, 1e-5 * assembled);
}

// The box chair's square seat and square legs have equal variances in a plane: their extents,
// hence the scale, must not depend on how the kit rotated them.
TEST(Normalization, ScaleOfAKitWithSquarePartsEqualsTheAssembledScale) {
    const io::Scene s = test::make_box_chair_scene();
    const double assembled = pipeline::object_scale(s);
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        // A kit file stores each part's moved vertices (no node transform to undo).
        io::Scene kit = s;
        for (std::size_t i = 0; i < kit.parts.size(); ++i)
            kit.parts[i].mesh =
                test::transformed(kit.parts[i].mesh, test::random_rigid(seed * 100 + i));
        EXPECT_NEAR(pipeline::object_scale(kit), assembled, 1e-5 * assembled) << "seed " << seed;
    }
}

// Scaling the whole object scales nothing after normalization.
TEST(Normalization, ScalingTheObjectChangesNothingAfterNormalization) {
    io::Scene s = test::make_box_chair_scene();
    s.parts[5].mesh = test::make_asymmetric_mesh();
    const auto f1 = pipeline::fit_canonical_frames(s);
    const io::Scene n1 = pipeline::normalize_scene(s, f1, pipeline::object_scale(f1));
    const io::Scene big = scaled(s, 7.5);
    const auto f2 = pipeline::fit_canonical_frames(big);
    const io::Scene n2 = pipeline::normalize_scene(big, f2, pipeline::object_scale(f2));
    for (std::size_t i = 0; i < s.parts.size(); ++i) {
        EXPECT_MATRIX_NEAR(n2.parts[i].mesh.positions, n1.parts[i].mesh.positions, 1e-5);
        EXPECT_MATRIX_NEAR(n2.parts[i].transform, n1.parts[i].transform, 1e-5);
    }
}

// normalize_scene moves each mesh into its canonical frame but keeps the object's look: world
// positions are the input's divided by the scale.
TEST(Normalization, NormalizedSceneKeepsTheAssembly) {
    io::Scene s = test::make_box_chair_scene();
    s.parts[1].mesh = test::make_asymmetric_mesh();
    const auto frames = pipeline::fit_canonical_frames(s);
    const double scale = pipeline::object_scale(frames);
    const io::Scene n = pipeline::normalize_scene(s, frames, scale);
    for (std::size_t i = 0; i < s.parts.size(); ++i) {
        const Eigen::MatrixX3d before = io::world_positions(s.parts[i]) / scale;
        EXPECT_MATRIX_NEAR(io::world_positions(n.parts[i]), before, 1e-5);
        // The mesh is centred at its area centroid.
        const io::Mesh& m = n.parts[i].mesh;
        EXPECT_LT(std::abs(m.positions.col(0).maxCoeff() - m.positions.col(0).minCoeff() -
                           frames[i].extents[0] / scale),
                  1e-5);
    }
}

}  // namespace
}  // namespace partasm
