#include "pipeline/geometry/surface_sampling.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "io/error.h"
#include "pipeline/batch/parallel.h"
#include "tests/pipeline/fixtures.h"

namespace partasm {
namespace {

using pipeline::SampleMode;
using pipeline::SampleOptions;

// Which face of the box [lo, hi] a point lies on (-1: none within tol); 0..5 = -x,+x,-y,+y,-z,+z.
int box_face(const Eigen::Vector3f& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
             double tol = 1e-5) {
    for (int a = 0; a < 3; ++a) {
        if (std::abs(p[a] - lo[a]) < tol) return 2 * a;
        if (std::abs(p[a] - hi[a]) < tol) return 2 * a + 1;
    }
    return -1;
}

TEST(SurfaceSampling, GivesExactlyNPointsOnTheSurface) {
    const Eigen::Vector3d lo(-0.5, -1, -1.5), hi(0.5, 1, 1.5);
    const io::Part part = test::make_part("box", test::make_box_mesh(lo, hi));
    for (SampleMode mode : {SampleMode::outer, SampleMode::all}) {
        SampleOptions o;
        o.points = 777;
        o.mode = mode;
        const pipeline::PartSamples s = pipeline::sample_part(part, o);
        ASSERT_EQ(s.points.rows(), 777);
        ASSERT_EQ(s.normals.rows(), 777);
        EXPECT_FALSE(s.used_fallback);
        for (Eigen::Index i = 0; i < s.points.rows(); ++i) {
            const Eigen::Vector3f p = s.points.row(i).transpose();
            const int face = box_face(p, lo, hi);
            ASSERT_GE(face, 0) << "point " << p.transpose() << " is not on the box surface";
            EXPECT_NEAR(s.normals.row(i).norm(), 1.0, 1e-5);
            // The outward normal of that face.
            EXPECT_NEAR(s.normals(i, face / 2), face % 2 ? 1.0 : -1.0, 1e-5)
                << "mode " << pipeline::to_string(mode) << " point " << p.transpose();
        }
    }
}

// Cauchy-Crofton: hits per face of a 1 x 2 x 3 box are proportional to face area. Chi-square
// with 5 degrees of freedom; 20.52 is the 0.999 quantile.
TEST(SurfaceSampling, HitsAreUniformOverAreaChiSquare) {
    const Eigen::Vector3d lo(0, 0, 0), hi(1, 2, 3);
    const io::Part part = test::make_part("box", test::make_box_mesh(lo, hi));
    const std::array<double, 6> area = {6, 6, 3, 3, 2, 2};
    for (SampleMode mode : {SampleMode::outer, SampleMode::all}) {
        SampleOptions o;
        o.points = 12000;
        o.oversampling = 1;
        o.farthest_point = false;  // the raw hits, to test their distribution
        o.mode = mode;
        o.seed = 7;
        const pipeline::PartSamples s = pipeline::sample_part(part, o);
        std::array<double, 6> count{};
        for (Eigen::Index i = 0; i < s.points.rows(); ++i) {
            const int face = box_face(s.points.row(i).transpose(), lo, hi);
            ASSERT_GE(face, 0);
            count[std::size_t(face)] += 1;
        }
        double chi2 = 0;
        for (int f = 0; f < 6; ++f) {
            const double expected = o.points * area[std::size_t(f)] / 22.0;
            chi2 +=
                (count[std::size_t(f)] - expected) * (count[std::size_t(f)] - expected) / expected;
        }
        EXPECT_LT(chi2, 20.52) << "mode " << pipeline::to_string(mode);
    }
}

// A box with a duplicate face inside it (a wall at x = 0.5): `all` samples the wall, `outer`
// never does.
TEST(SurfaceSampling, OuterNeverSamplesInteriorDuplicateFace) {
    io::Mesh mesh = test::make_box_mesh({0, 0, 0}, {1, 1, 1});
    io::Mesh wall =
        test::make_box_mesh({0.5, 0.1, 0.1}, {0.5, 0.9, 0.9});  // flat: two coplanar quads
    test::append_mesh(mesh, wall);
    const io::Part part = test::make_part("box_with_wall", mesh);
    auto on_wall = [](const pipeline::PartSamples& s) {
        int n = 0;
        for (Eigen::Index i = 0; i < s.points.rows(); ++i)
            if (std::abs(s.points(i, 0) - 0.5f) < 1e-5f) ++n;
        return n;
    };
    SampleOptions o;
    o.points = 1000;
    o.mode = SampleMode::all;
    const int all_hits = on_wall(pipeline::sample_part(part, o));
    o.mode = SampleMode::outer;
    const int outer_hits = on_wall(pipeline::sample_part(part, o));
    EXPECT_GT(all_hits, 50) << "all mode should sample the interior wall";
    EXPECT_EQ(outer_hits, 0) << "outer mode sampled the interior wall";
}

TEST(SurfaceSampling, OuterNormalsFaceOutwardsWhateverTheWinding) {
    io::Mesh mesh = test::make_box_mesh({-1, -1, -1}, {1, 1, 1});
    for (Eigen::Index f = 0; f < mesh.triangles.rows(); f += 2)
        std::swap(mesh.triangles(f, 1), mesh.triangles(f, 2));
    const pipeline::PartSamples s =
        pipeline::sample_part(test::make_part("flipped", mesh), SampleOptions{});
    for (Eigen::Index i = 0; i < s.points.rows(); ++i)
        ASSERT_GT(s.normals.row(i).dot(s.points.row(i)), 0.0f)
            << "inward normal at " << s.points.row(i);
}

TEST(SurfaceSampling, ZeroAreaPartIsAnErrorNamingThePart) {
    io::Mesh mesh;
    mesh.positions.resize(3, 3);
    mesh.positions << 0, 0, 0, 1, 1, 1, 2, 2, 2;  // collinear
    mesh.triangles.resize(1, 3);
    mesh.triangles << 0, 1, 2;
    try {
        pipeline::sample_part(test::make_part("flat_leg", mesh), SampleOptions{});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::geometry);
        EXPECT_NE(std::string(e.what()).find("flat_leg"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("zero surface area"), std::string::npos) << e.what();
    }
    io::Mesh empty;
    EXPECT_THROW(pipeline::sample_part(test::make_part("nothing", empty), SampleOptions{}), Error);
}

// A sliver whose area is ~1e-6 of its bounding sphere's cross-section gets almost no line hits
// and falls back to area-weighted triangle sampling.
TEST(SurfaceSampling, SliverFallsBackToAreaSampling) {
    io::Mesh mesh;
    mesh.positions.resize(3, 3);
    mesh.positions << 0, 0, 0, 1, 0, 0, 0, 1e-6f, 0;
    mesh.triangles.resize(1, 3);
    mesh.triangles << 0, 1, 2;
    // Lines enter through the sliver's (flat) bounding box, so about every second one hits it:
    // one block of 1024 lines gives far fewer hits than the 2000 points asked for.
    SampleOptions o;
    o.points = 2000;
    o.max_lines = 1024;
    const pipeline::PartSamples s = pipeline::sample_part(test::make_part("sliver", mesh), o);
    EXPECT_TRUE(s.used_fallback);
    ASSERT_EQ(s.points.rows(), 2000);
    for (Eigen::Index i = 0; i < s.points.rows(); ++i) {
        EXPECT_NEAR(s.points(i, 2), 0.0, 1e-9);
        EXPECT_GE(s.points(i, 0), -1e-6);
        EXPECT_LE(s.points(i, 0) + s.points(i, 1) * 1e6, 1.0 + 1e-4);
    }
}

TEST(SurfaceSampling, DeterministicAcrossThreadCounts) {
    const io::Scene chair = test::make_box_chair_scene();
    SampleOptions o;
    o.points = 300;
    o.seed = 42;
    pipeline::set_thread_count(1);
    const auto one = pipeline::sample_parts(chair, o);
    pipeline::set_thread_count(2);
    const auto two = pipeline::sample_parts(chair, o);
    pipeline::set_thread_count(0);
    const auto all = pipeline::sample_parts(chair, o);
    ASSERT_EQ(one.size(), chair.parts.size());
    for (std::size_t i = 0; i < one.size(); ++i) {
        EXPECT_TRUE(one[i].points == two[i].points) << "part " << i;
        EXPECT_TRUE(one[i].points == all[i].points) << "part " << i;
        EXPECT_TRUE(one[i].normals == all[i].normals) << "part " << i;
    }
    // Part i is part_seed(seed, i) of sample_part, and other seeds give other points.
    SampleOptions single = o;
    single.seed = pipeline::part_seed(o.seed, 3);
    EXPECT_TRUE(pipeline::sample_part(chair.parts[3], single).points == one[3].points);
    single.seed = 43;
    EXPECT_FALSE(pipeline::sample_part(chair.parts[3], single).points == one[3].points);
}

TEST(SurfaceSampling, ErrorsComeFromTheLowestFailingPart) {
    io::Scene s = test::make_box_chair_scene();
    s.parts[2].mesh.triangles.resize(0, 3);
    s.parts[4].mesh.triangles.resize(0, 3);
    try {
        pipeline::sample_parts(s, SampleOptions{});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'" + s.parts[2].name + "'"), std::string::npos)
            << e.what();
    }
}

TEST(SurfaceSampling, ParsesModes) {
    EXPECT_EQ(pipeline::parse_sample_mode("all"), SampleMode::all);
    EXPECT_EQ(pipeline::parse_sample_mode("outer"), SampleMode::outer);
    EXPECT_THROW(pipeline::parse_sample_mode("inner"), Error);
}

}  // namespace
}  // namespace partasm
