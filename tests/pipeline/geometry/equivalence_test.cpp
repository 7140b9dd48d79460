#include "pipeline/geometry/equivalence.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "pipeline/geometry/normalization.h"
#include "tests/pipeline/fixtures.h"

namespace partasm {
namespace {

// Partition as a canonical form: for every element, the smallest index in its class.
std::vector<int> partition_of(const std::vector<int>& ids) {
    std::map<int, int> first;
    for (int i = 0; i < int(ids.size()); ++i) first.emplace(ids[std::size_t(i)], i);
    std::vector<int> out;
    for (int id : ids) out.push_back(first[id]);
    return out;
}

// Four identical legs, a seat, a back within 10% of the seat, and an odd part; each leg's
// extents come in a different axis order (as near-equal variances can order them).
TEST(Equivalence, ChairClassesRegardlessOfInputOrder) {
    const std::vector<Eigen::Vector3d> parts = {
        {0.45, 0.05, 0.05}, {0.05, 0.45, 0.05}, {0.45, 0.05, 0.05}, {0.05, 0.05, 0.45},  // legs
        {0.5, 0.5, 0.05},                                                                // seat
        {0.5, 0.47, 0.05},                                                               // back
        {0.3, 0.1, 0.02},                                                                // odd
    };
    const std::vector<int> expected_class = {0, 0, 0, 0, 1, 1, 2};
    std::vector<int> order = {0, 1, 2, 3, 4, 5, 6};
    int permutations = 0;
    do {
        std::vector<Eigen::Vector3d> input;
        for (int k : order) input.push_back(parts[std::size_t(k)]);
        const std::vector<int> ids = pipeline::find_equivalence_classes(input);
        // Same partition as expected, ids numbered by first appearance.
        std::vector<int> expected;
        for (int k : order) expected.push_back(expected_class[std::size_t(k)]);
        ASSERT_EQ(partition_of(ids), partition_of(expected));
        int next = 0;
        for (int id : ids) {
            ASSERT_LE(id, next);
            if (id == next) ++next;
        }
        ++permutations;
    } while (std::next_permutation(order.begin(), order.end()));
    EXPECT_EQ(permutations, 5040);
}

// a ~ b and b ~ c but not a ~ c: union-find puts all three in one class in every order
// (first-match assignment would depend on the order).
TEST(Equivalence, ChainsJoinInAnyOrder) {
    const std::vector<Eigen::Vector3d> chain = {{1.0, 1, 1}, {1.15, 1, 1}, {1.3, 1, 1}};
    std::vector<int> order = {0, 1, 2};
    do {
        std::vector<Eigen::Vector3d> input;
        for (int k : order) input.push_back(chain[std::size_t(k)]);
        EXPECT_EQ(pipeline::find_equivalence_classes(input), (std::vector<int>{0, 0, 0}));
    } while (std::next_permutation(order.begin(), order.end()));
}

TEST(Equivalence, ThresholdAndAxisOrderAreConfigurable) {
    const std::vector<Eigen::Vector3d> e = {{0.5, 0.5, 0.05}, {0.5, 0.47, 0.05}, {0.05, 0.5, 0.5}};
    EXPECT_EQ(pipeline::find_equivalence_classes(e), (std::vector<int>{0, 0, 0}));
    pipeline::EquivalenceOptions strict;
    strict.threshold = 0.01;
    EXPECT_EQ(pipeline::find_equivalence_classes(e, strict), (std::vector<int>{0, 1, 0}));
    pipeline::EquivalenceOptions unsorted;
    unsorted.sort_extents = false;
    EXPECT_EQ(pipeline::find_equivalence_classes(e, unsorted), (std::vector<int>{0, 0, 1}));
    EXPECT_EQ(
        pipeline::find_equivalence_classes({Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}),
        (std::vector<int>{0, 0}));
    EXPECT_TRUE(pipeline::find_equivalence_classes({}).empty());
}

// End to end on the chair fixture: canonical extents of the parts, legs equivalent.
TEST(Equivalence, ChairFixtureFromCanonicalFrames) {
    const io::Scene chair = test::make_box_chair_scene();
    std::vector<Eigen::Vector3d> extents;
    for (const auto& f : pipeline::fit_canonical_frames(chair)) extents.push_back(f.extents);
    // seat, leg_0..3, back (the back is the seat turned upright: same extents).
    EXPECT_EQ(pipeline::find_equivalence_classes(extents), (std::vector<int>{0, 1, 1, 1, 1, 0}));
}

}  // namespace
}  // namespace partasm
