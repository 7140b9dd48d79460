#include "pipeline/geometry/canonical_frame.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "io/error.h"
#include "pipeline/geometry/surface_sampling.h"
#include "tests/pipeline/fixtures.h"

namespace partasm {
namespace {

using pipeline::CanonicalFrame;

void expect_valid_rotation(const CanonicalFrame& f) {
    const Eigen::Matrix3d r = f.canonical_to_local.topLeftCorner<3, 3>();
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-9) << r;
    EXPECT_NEAR(r.determinant(), 1.0, 1e-9);
    EXPECT_TRUE(f.canonical_to_local.allFinite());
    EXPECT_TRUE((f.canonical_to_local.row(3).transpose() - Eigen::Vector4d(0, 0, 0, 1)).isZero());
}

// Largest distance from a point of a to the nearest point of b (symmetric copies match too).
double set_distance(const io::MatrixX3f& a, const io::MatrixX3f& b) {
    double worst = 0;
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
        double best = 1e300;
        for (Eigen::Index k = 0; k < b.rows(); ++k)
            best = std::min(best, double((a.row(i) - b.row(k)).norm()));
        worst = std::max(worst, best);
    }
    return worst;
}

// A mesh of the single triangle (a, b, c).
io::Mesh one_triangle(const Eigen::RowVector3f& a, const Eigen::RowVector3f& b,
                      const Eigen::RowVector3f& c) {
    io::Mesh m;
    m.positions.resize(3, 3);
    m.positions << a, b, c;
    m.triangles.resize(1, 3);
    m.triangles << 0, 1, 2;
    return m;
}

TEST(CanonicalFrame, IgnoresRigidMotion) {
    const io::Mesh mesh = test::make_asymmetric_mesh();
    const CanonicalFrame f0 = pipeline::fit_canonical_frame(mesh);
    expect_valid_rotation(f0);
    const io::MatrixX3f c0 = pipeline::to_canonical_points(f0, mesh.positions);
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        const io::Mesh moved = test::transformed(mesh, test::random_rigid(seed));
        const CanonicalFrame f = pipeline::fit_canonical_frame(moved);
        expect_valid_rotation(f);
        // Same vertex order, so rows match one to one.
        EXPECT_MATRIX_NEAR(pipeline::to_canonical_points(f, moved.positions), c0, 1e-5);
        EXPECT_MATRIX_NEAR(f.extents, f0.extents, 1e-5);
    }
}

TEST(CanonicalFrame, AxesByDecreasingVarianceWithPositiveSkew) {
    const io::Mesh mesh = test::make_asymmetric_mesh();
    const CanonicalFrame f = pipeline::fit_canonical_frame(mesh);
    EXPECT_GT(f.variances[0], f.variances[1]);
    EXPECT_GT(f.variances[1], f.variances[2]);
    // Third moments of a dense area sample along each canonical axis: the two axes fixed by the
    // sign rule are positive (the third follows from right-handedness).
    const io::MatrixX3f pts = pipeline::to_canonical_points(
        f, pipeline::sample_triangles_uniform(mesh, 200000, 5).points);
    const Eigen::Vector3d mean = pts.cast<double>().colwise().mean();
    EXPECT_LT(mean.norm(), 0.01) << "origin at the area centroid";
    Eigen::Vector3d m3 = Eigen::Vector3d::Zero(), m2 = Eigen::Vector3d::Zero();
    for (Eigen::Index i = 0; i < pts.rows(); ++i)
        for (int a = 0; a < 3; ++a) {
            m2[a] += std::pow(double(pts(i, a)), 2) / double(pts.rows());
            m3[a] += std::pow(double(pts(i, a)), 3) / double(pts.rows());
        }
    EXPECT_GT(m3[0], 0.0);
    EXPECT_GT(m3[1], 0.0);
    EXPECT_NEAR(m2[0], f.variances[0], 0.02 * f.variances[0]);
    // The 1 x 2 x 3 main box dominates: axis 1 is the long local z, axis 3 the short local x.
    EXPECT_GT(std::abs(f.canonical_to_local(2, 0)), 0.95);
    EXPECT_GT(std::abs(f.canonical_to_local(0, 2)), 0.95);
}

// A symmetric part (a box) moved rigidly gets the same canonical points up to a symmetry of
// the box: the canonical vertex SET is the same.
TEST(CanonicalFrame, SymmetricPartGivesASymmetricCopy) {
    const io::Mesh box = test::make_box_mesh({0, 0, 0}, {1, 2, 3});
    const io::MatrixX3f c0 =
        pipeline::to_canonical_points(pipeline::fit_canonical_frame(box), box.positions);
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const io::Mesh moved = test::transformed(box, test::random_rigid(seed));
        const CanonicalFrame f = pipeline::fit_canonical_frame(moved);
        expect_valid_rotation(f);
        EXPECT_LT(set_distance(pipeline::to_canonical_points(f, moved.positions), c0), 1e-5);
        EXPECT_MATRIX_NEAR(f.extents, Eigen::Vector3d(3, 2, 1), 1e-5);
    }
}

TEST(CanonicalFrame, DegenerateShapesGetValidDeterministicFrames) {
    const io::Mesh triangle = one_triangle({0, 0, 0}, {2, 0, 0}, {0, 1, 0});
    const std::vector<io::Mesh> shapes = {
        test::make_box_mesh({-1, -1, -1}, {1, 1, 1}),   // cube: all variances equal
        test::make_box_mesh({0, 0, 0}, {1, 1, 0.01}),   // square panel: two equal
        test::make_box_mesh({0, 0, 0}, {0.1, 0.1, 3}),  // square rod: two equal
        test::make_box_mesh({0, 0, 0}, {1, 2, 0}),      // flat (zero-thickness) panel
        triangle,
    };
    for (std::size_t k = 0; k < shapes.size(); ++k) {
        SCOPED_TRACE("shape " + std::to_string(k));
        const CanonicalFrame a = pipeline::fit_canonical_frame(shapes[k]);
        const CanonicalFrame b = pipeline::fit_canonical_frame(shapes[k]);
        expect_valid_rotation(a);
        EXPECT_TRUE(a.canonical_to_local == b.canonical_to_local);
        EXPECT_TRUE(a.extents.allFinite());
    }
    const CanonicalFrame cube = pipeline::fit_canonical_frame(shapes[0]);
    EXPECT_TRUE(cube.variance_tie[0] && cube.variance_tie[1]);
    // The cube's axes follow its edges: the rotation is a signed permutation.
    EXPECT_TRUE(
        (cube.canonical_to_local.topLeftCorner<3, 3>().cwiseAbs().colwise().maxCoeff().isOnes(
            1e-9)));
    EXPECT_MATRIX_NEAR(cube.extents, Eigen::Vector3d(2, 2, 2), 1e-9);
    const CanonicalFrame rod = pipeline::fit_canonical_frame(shapes[2]);
    EXPECT_TRUE(rod.variance_tie[1]);
    EXPECT_NEAR(rod.extents[0], 3.0, 1e-6);
    const CanonicalFrame panel = pipeline::fit_canonical_frame(shapes[1]);
    EXPECT_TRUE(panel.variance_tie[0]);
    EXPECT_NEAR(panel.extents[2], 0.01, 1e-6);
}

// Equal variances leave the eigenvectors free inside a plane (or in space); the frame must still
// move with the part, so a rotated square panel, square rod or cube keeps its canonical vertex
// set and its box extents (on which the object scale depends).
TEST(CanonicalFrame, DegenerateShapesIgnoreRigidMotion) {
    const std::vector<io::Mesh> shapes = {
        test::make_box_mesh({0, 0, 0}, {0.45, 0.45, 0.04}),  // square seat
        test::make_box_mesh({0, 0, 0}, {0.04, 0.04, 0.7}),   // square leg
        test::make_box_mesh({-1, -1, -1}, {1, 1, 1}),        // cube
    };
    for (std::size_t k = 0; k < shapes.size(); ++k) {
        SCOPED_TRACE("shape " + std::to_string(k));
        const CanonicalFrame f0 = pipeline::fit_canonical_frame(shapes[k]);
        const io::MatrixX3f c0 = pipeline::to_canonical_points(f0, shapes[k].positions);
        for (std::uint64_t seed = 1; seed <= 8; ++seed) {
            const io::Mesh moved = test::transformed(shapes[k], test::random_rigid(seed));
            const CanonicalFrame f = pipeline::fit_canonical_frame(moved);
            expect_valid_rotation(f);
            EXPECT_LT(set_distance(pipeline::to_canonical_points(f, moved.positions), c0), 1e-5);
            EXPECT_MATRIX_NEAR(f.extents, f0.extents, 1e-5);
        }
    }
}

// The closed-form covariance (the default) and CGAL's triangle fitting give the same frame.
TEST(CanonicalFrame, ClosedFormEqualsCgal) {
    pipeline::CanonicalFrameOptions cgal;
    cgal.covariance = pipeline::FrameCovariance::cgal;
    std::vector<io::Mesh> shapes = {test::make_asymmetric_mesh(),
                                    test::make_box_mesh({0, 0, 0}, {0.45, 0.45, 0.04}),
                                    test::make_box_mesh({0, 0, 0}, {1, 2, 3})};
    // Far from the origin too (cancellation).
    Eigen::Matrix4d far = test::random_rigid(3);
    far.topRightCorner<3, 1>() += Eigen::Vector3d(1000, -2000, 500);
    shapes.push_back(test::transformed(test::make_asymmetric_mesh(), far));
    for (std::size_t k = 0; k < shapes.size(); ++k) {
        SCOPED_TRACE("shape " + std::to_string(k));
        const CanonicalFrame a = pipeline::fit_canonical_frame(shapes[k]);
        const CanonicalFrame b = pipeline::fit_canonical_frame(shapes[k], cgal);
        EXPECT_MATRIX_NEAR(a.canonical_to_local, b.canonical_to_local, 1e-7);
        EXPECT_MATRIX_NEAR(a.extents, b.extents, 1e-7);
        EXPECT_MATRIX_NEAR(a.variances, b.variances, 1e-7);
    }
}

TEST(CanonicalFrame, ZeroAreaIsAnError) {
    const io::Mesh mesh = one_triangle({0, 0, 0}, {1, 0, 0}, {2, 0, 0});  // collinear
    EXPECT_THROW(pipeline::fit_canonical_frame(mesh), Error);
}

}  // namespace
}  // namespace partasm
