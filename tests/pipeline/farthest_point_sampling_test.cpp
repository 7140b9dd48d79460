#include "pipeline/farthest_point_sampling.h"

#include <gtest/gtest.h>

#include <set>

#include "pipeline/surface_sampling.h"
#include "tests/pipeline/fixtures.h"

namespace partasm {
namespace {

// Largest distance from any point of `dense` to its nearest point of `samples`.
double largest_gap(const io::MatrixX3f& dense, const io::MatrixX3f& samples) {
    double worst = 0;
    for (Eigen::Index i = 0; i < dense.rows(); ++i) {
        double best = 1e300;
        for (Eigen::Index k = 0; k < samples.rows(); ++k)
            best = std::min(best, double((dense.row(i) - samples.row(k)).squaredNorm()));
        worst = std::max(worst, best);
    }
    return std::sqrt(worst);
}

// On a unit cube (area 6), 1000 points in an ideal hexagonal layout leave gaps of
// sqrt(0.006 / 2.598) = 0.048; greedy farthest-point sampling is a 2-approximation of the best
// covering, so its largest gap must stay below 0.096 (measured: 0.076). Random sampling with the
// same count leaves clearly larger gaps (measured: 0.128).
TEST(FarthestPointSampling, CoversTheSurfaceWithinABound) {
    const io::Part cube = test::make_part("cube", test::make_box_mesh({0, 0, 0}, {1, 1, 1}));
    const io::MatrixX3f dense = pipeline::sample_triangles_uniform(cube.mesh, 20000, 99).points;
    pipeline::SampleOptions o;
    o.points = 1000;
    const pipeline::PartSamples fps = pipeline::sample_part(cube, o);
    ASSERT_EQ(fps.points.rows(), 1000);
    const double gap = largest_gap(dense, fps.points);
    EXPECT_LT(gap, 0.096);
    o.farthest_point = false;
    const double random_gap = largest_gap(dense, pipeline::sample_part(cube, o).points);
    EXPECT_GT(random_gap, 1.3 * gap) << "FPS should cover better than random sampling";
}

TEST(FarthestPointSampling, PicksDistinctRowsDeterministically) {
    io::MatrixX3f pts(6, 3);
    pts << 0, 0, 0, 0, 0, 0, 1, 0, 0, 1, 0, 0, 5, 0, 0, 5, 0, 0;  // duplicates
    const std::vector<int> picked = pipeline::farthest_point_sampling(pts, 6);
    ASSERT_EQ(picked.size(), 6u);
    EXPECT_EQ(std::set<int>(picked.begin(), picked.end()).size(), 6u);
    // Centroid x = 2: farthest is x = 5 (lowest index 4), then x = 0 (index 0), then x = 1.
    EXPECT_EQ(picked[0], 4);
    EXPECT_EQ(picked[1], 0);
    EXPECT_EQ(picked[2], 2);
    EXPECT_EQ(pipeline::farthest_point_sampling(pts, 6), picked);
    EXPECT_TRUE(pipeline::farthest_point_sampling(pts, 0).empty());
}

}  // namespace
}  // namespace partasm
