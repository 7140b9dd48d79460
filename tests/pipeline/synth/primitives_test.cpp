// The generator's closed-mesh primitives (pipeline/synth/primitives.h): the board with a hole
// (hand holes, cable slots) is closed, outward oriented, keeps its exact outline and loses the
// hole's volume; a hole outside the board is a programming error. The bent board (curved chair
// backs) is closed, bowed as documented and holds an annular sector's volume.
#include "pipeline/synth/primitives.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/synth/validate.h"

namespace partasm {
namespace {

using namespace pipeline::synth;

/// The generator's own mesh checks (closed, no zero-area triangles, positive volume) on one mesh.
std::vector<std::string> mesh_problems(const io::Mesh& m) {
    SynthShape s;
    s.scene.parts.push_back(io::Part{"board", m});
    return check_part_meshes(s);
}

/// The signed volume (what check_part_meshes tests the sign of).
double volume_of(const io::Mesh& m) {
    double volume = 0.0;
    for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
        const Eigen::Vector3d a = m.positions.row(m.triangles(t, 0)).cast<double>().transpose();
        const Eigen::Vector3d b = m.positions.row(m.triangles(t, 1)).cast<double>().transpose();
        const Eigen::Vector3d c = m.positions.row(m.triangles(t, 2)).cast<double>().transpose();
        volume += a.dot(b.cross(c)) / 6.0;
    }
    return volume;
}

TEST(SynthPrimitives, BoardWithHoleIsClosedKeepsItsOutlineAndLosesTheHole) {
    const Vec3 size(0.4, 0.3, 0.015);
    for (const auto& [hole, centre] :
         std::vector<std::pair<Vec2, Vec2>>{{{0.1, 0.03}, {0.0, 0.09}},      // a hand hole
                                            {{0.03, 0.12}, {-0.12, -0.05}},  // an upright slot
                                            {{0.05, 0.05}, {0.1, 0.0}}}) {   // round
        for (int segments : {8, 16, 32}) {
            const io::Mesh m = make_board_with_hole(size, hole, centre, segments);
            EXPECT_EQ(mesh_problems(m), std::vector<std::string>{}) << segments;
            const double volume = volume_of(m);
            // The stadium's exact area; the polygon cuts a little off its round ends (within the
            // 2 % below).
            const double r = 0.5 * std::min(hole.x(), hole.y());
            const double len = std::max(hole.x(), hole.y()) - 2 * r;
            const double hole_area = 3.14159265358979 * r * r + 2 * r * len;
            EXPECT_GT(volume, 0.0);
            EXPECT_LT(volume, size.prod()) << segments;
            EXPECT_NEAR(volume, size.prod() - hole_area * size.z(), 0.02 * size.prod()) << segments;
            // The outline is the exact rectangle: its corners are vertices, nothing lies outside.
            const Eigen::Vector3f lo = m.positions.colwise().minCoeff().transpose();
            const Eigen::Vector3f hi = m.positions.colwise().maxCoeff().transpose();
            EXPECT_TRUE(lo.isApprox((-0.5 * size).cast<float>(), 1e-6f));
            EXPECT_TRUE(hi.isApprox((0.5 * size).cast<float>(), 1e-6f));
            int corners = 0;
            for (Eigen::Index v = 0; v < m.positions.rows(); ++v)
                if (std::abs(std::abs(m.positions(v, 0)) - 0.5f * float(size.x())) < 1e-6f &&
                    std::abs(std::abs(m.positions(v, 1)) - 0.5f * float(size.y())) < 1e-6f)
                    ++corners;
            EXPECT_EQ(corners, 8);  // 4 corners, front and back
        }
    }
}

// A hole reaching the edge is a generator bug (PARTASM_ASSERT aborts, naming it).
TEST(SynthPrimitives, BentBoardIsClosedBowedBackwardsWithTheAnnularSectorsVolume) {
    const double w = 0.42, h = 0.5, t = 0.018, sag = 0.04;
    const int segments = 16;
    const io::Mesh m = make_bent_board(w, h, t, sag, segments);
    const auto problems = mesh_problems(m);
    EXPECT_TRUE(problems.empty()) << (problems.empty() ? "" : problems.front());
    // The mid-surface's circle through the chord's ends and the sagitta.
    const double R = (0.25 * w * w + sag * sag) / (2.0 * sag), alpha = std::asin(0.5 * w / R);
    // An annular sector's volume, less what the 16 chords cut off the arcs.
    const double exact = h * alpha * 2.0 * R * t;
    const double chords = h * segments * R * t * std::sin(2.0 * alpha / segments);
    EXPECT_NEAR(volume_of(m), chords, 1e-4 * exact);
    EXPECT_NEAR(volume_of(m), exact, 0.01 * exact);
    const Eigen::RowVector3f lo = m.positions.colwise().minCoeff();
    const Eigen::RowVector3f hi = m.positions.colwise().maxCoeff();
    EXPECT_NEAR(lo.y(), 0.0, 1e-6);
    EXPECT_NEAR(hi.y(), h, 1e-6);
    // The apex's back at z = 0, the ends' fronts t + sag - t sag / (2R) in front of it.
    EXPECT_NEAR(lo.z(), 0.0, 1e-6);
    EXPECT_NEAR(hi.z(), t + sag - t * sag / (2.0 * R), 1e-6);
    // Symmetric about x = 0; the outer ends reach a little past the mid-surface's chord.
    EXPECT_NEAR(lo.x(), -hi.x(), 1e-6);
    EXPECT_GT(hi.x(), 0.5 * w);
    EXPECT_LT(hi.x(), 0.5 * w + t);
}

TEST(SynthPrimitives, BentRailIsClosedWithSquareEndsAndTheClippedAnnulusVolume) {
    const double L = 0.44, h = 0.03, w = 0.05, sag = 0.035;
    for (const int segments : {2, 9, 16}) {
        const io::Mesh m = make_bent_rail(L, h, w, sag, segments);
        const auto problems = mesh_problems(m);
        EXPECT_TRUE(problems.empty()) << (problems.empty() ? "" : problems.front());
        const double R = (0.25 * L * L + sag * sag) / (2.0 * sag);
        const double ro = R + 0.5 * w, ri = R - 0.5 * w, x = 0.5 * L;
        // The area between the two arcs over |x| <= L/2, extruded by h (the polygon's chords
        // cut a little off the outer arc and add a little inside the inner one).
        const auto F = [x](double r) {
            return 0.5 * (x * std::sqrt(r * r - x * x) + r * r * std::asin(x / r));
        };
        const double exact = h * 2.0 * (F(ro) - F(ri));
        EXPECT_NEAR(volume_of(m), exact, (segments == 2 ? 0.05 : 0.01) * exact) << segments;
        const Eigen::RowVector3f lo = m.positions.colwise().minCoeff();
        const Eigen::RowVector3f hi = m.positions.colwise().maxCoeff();
        // Square ends: exactly the length along X; in the end planes the 4 corners of each end
        // and its cap's centre.
        EXPECT_NEAR(lo.x(), -x, 1e-6);
        EXPECT_NEAR(hi.x(), x, 1e-6);
        int at_ends = 0;
        for (Eigen::Index i = 0; i < m.positions.rows(); ++i)
            at_ends += std::abs(std::abs(m.positions(i, 0)) - x) < 1e-6 ? 1 : 0;
        EXPECT_EQ(at_ends, 10) << segments;
        EXPECT_NEAR(lo.y(), 0.0, 1e-6);
        EXPECT_NEAR(hi.y(), h, 1e-6);
        // The outer apex at z = 0 (with an even number of steps a ring lies on it), the inner
        // surface's ends the farthest forward.
        if (segments % 2 == 0) EXPECT_NEAR(lo.z(), 0.0, 1e-6);
        EXPECT_GE(lo.z(), -1e-6);
        EXPECT_NEAR(hi.z(), ro - std::sqrt(ri * ri - x * x), 1e-6);
    }
}

TEST(SynthPrimitivesDeathTest, BoardWithHoleAbortsOnAHoleReachingTheEdge) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    EXPECT_DEATH(make_board_with_hole({0.4, 0.3, 0.015}, {0.1, 0.03}, {0.0, 0.14}, 16),
                 "inside the board");
    EXPECT_DEATH(make_board_with_hole({0.4, 0.3, 0.015}, {0.45, 0.03}, {0.0, 0.0}, 16),
                 "inside the board");
    EXPECT_DEATH(make_board_with_hole({0.4, 0.3, 0.015}, {0.1, 0.03}, {0.0, 0.0}, 4),
                 "bad hole or segments");
}

TEST(SynthPrimitivesDeathTest, BentRailAbortsWhenItsInnerSurfaceCannotReachTheEnds) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    EXPECT_DEATH(make_bent_rail(0.4, 0.03, 0.05, 0.3, 8), "bent too tightly");
    EXPECT_DEATH(make_bent_rail(0.4, 0.03, 0.05, 0.03, 1), "segments >= 2");
}

}  // namespace
}  // namespace partasm
