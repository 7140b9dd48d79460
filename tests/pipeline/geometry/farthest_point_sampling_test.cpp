#include "pipeline/geometry/farthest_point_sampling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <set>

#include "pipeline/geometry/surface_sampling.h"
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

// The plain O(N * count) scan that the pruned implementation must reproduce pick for pick.
std::vector<int> reference_fps(const io::MatrixX3f& p, int count) {
    const Eigen::RowVector3f c = p.colwise().mean();
    std::vector<float> d(std::size_t(p.rows()));
    std::size_t next = 0;
    for (Eigen::Index i = 0; i < p.rows(); ++i)
        if ((p.row(i) - c).squaredNorm() > (p.row(Eigen::Index(next)) - c).squaredNorm())
            next = std::size_t(i);
    std::fill(d.begin(), d.end(), std::numeric_limits<float>::max());
    std::vector<int> out;
    for (int k = 0; k < count; ++k) {
        out.push_back(int(next));
        for (Eigen::Index i = 0; i < p.rows(); ++i) {
            const float dx = p(i, 0) - p(Eigen::Index(next), 0),
                        dy = p(i, 1) - p(Eigen::Index(next), 1),
                        dz = p(i, 2) - p(Eigen::Index(next), 2);
            d[std::size_t(i)] = std::min(d[std::size_t(i)], dx * dx + dy * dy + dz * dz);
        }
        d[next] = -1.0f;
        next = std::size_t(std::max_element(d.begin(), d.end()) - d.begin());  // first maximum
    }
    return out;
}

TEST(FarthestPointSampling, PrunedPicksEqualThePlainScan) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int shape = 0; shape < 3; ++shape)
        for (int n : {1, 7, 64, 65, 1003, 5000}) {
            io::MatrixX3f p(n, 3);
            for (int i = 0; i < n; ++i)
                for (int k = 0; k < 3; ++k) p(i, k) = u(rng);
            if (shape == 1) p.col(2).setZero();                       // flat: a panel
            if (shape == 2) p = (p * 2.0f).array().round().matrix();  // many duplicates and ties
            const int count = std::min(n, 600);
            EXPECT_EQ(pipeline::farthest_point_sampling(p, count), reference_fps(p, count))
                << "n " << n << " shape " << shape;
        }
}

}  // namespace
}  // namespace partasm
