#include "pipeline/geometry/contacts.h"

#include <gtest/gtest.h>

#include <set>

#include "pipeline/geometry/normalization.h"
#include "pipeline/batch/parallel.h"
#include "pipeline/geometry/scramble.h"
#include "tests/pipeline/fixtures.h"

namespace partasm {
namespace {

struct Fitted {
    std::vector<pipeline::CanonicalFrame> frames;
    double scale = 0;
};

Fitted fit(const io::Scene& s) {
    Fitted f;
    f.frames = pipeline::fit_canonical_frames(s);
    f.scale = pipeline::object_scale(f.frames);
    return f;
}

// A contact point back in world coordinates (file units).
Eigen::Vector3d to_world(const io::Scene& s, const Fitted& f, const pipeline::Contact& c) {
    const Eigen::Matrix4d canonical_to_world =
        s.parts[std::size_t(c.i)].transform * f.frames[std::size_t(c.i)].canonical_to_local;
    const Eigen::Vector4d p((c.point_i * f.scale).homogeneous());
    return (canonical_to_world * p).head<3>();
}

io::Scene two_boxes(double gap) {
    io::Scene s;
    s.parts.push_back(test::make_part("base", test::make_box_mesh({0, 0, 0}, {1, 1, 1})));
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    t.topRightCorner<3, 1>() = Eigen::Vector3d(0.5, 0.5, 1.25 + gap);
    s.parts.push_back(
        test::make_part("top", test::make_box_mesh({-0.25, -0.25, -0.25}, {0.25, 0.25, 0.25}), t));
    return s;
}

TEST(Contacts, TwoTouchingBoxesGiveBothOrderedPairs) {
    const io::Scene s = two_boxes(0.0);
    const Fitted f = fit(s);
    const std::vector<pipeline::Contact> c = pipeline::find_contacts(s, f.frames, f.scale);
    ASSERT_EQ(c.size(), 2u);
    EXPECT_EQ(c[0].i, 0);
    EXPECT_EQ(c[0].j, 1);
    EXPECT_EQ(c[1].i, 1);
    EXPECT_EQ(c[1].j, 0);
    EXPECT_LT(c[0].squared_distance, 1e-10);
    // c_01 lies on the base's top face under the small box; c_10 on the small box's bottom.
    const Eigen::Vector3d p01 = to_world(s, f, c[0]), p10 = to_world(s, f, c[1]);
    EXPECT_NEAR(p01.z(), 1.0, 1e-6);
    EXPECT_NEAR(p10.z(), 1.0, 1e-6);
    for (const Eigen::Vector3d& p : {p01, p10}) {
        EXPECT_GE(p.x(), 0.25 - 1e-6);
        EXPECT_LE(p.x(), 0.75 + 1e-6);
        EXPECT_GE(p.y(), 0.25 - 1e-6);
        EXPECT_LE(p.y(), 0.75 + 1e-6);
    }
}

// scale = 1 (the base's extent): a gap g gives squared distance g^2 against the 1e-3 threshold.
TEST(Contacts, GapIsMeasuredInNormalizedUnits) {
    {
        const io::Scene s = two_boxes(0.02);
        const Fitted f = fit(s);
        const auto c = pipeline::find_contacts(s, f.frames, f.scale);
        ASSERT_EQ(c.size(), 2u);
        EXPECT_NEAR(c[0].squared_distance, 0.0004, 1e-6);
    }
    {
        const io::Scene s = two_boxes(0.1);
        const Fitted f = fit(s);
        EXPECT_TRUE(pipeline::find_contacts(s, f.frames, f.scale).empty());
        pipeline::ContactOptions loose;
        loose.squared_distance_threshold = 0.02;
        EXPECT_EQ(pipeline::find_contacts(s, f.frames, f.scale, loose).size(), 2u);
    }
}

// Edge-on-face contact that no vertex of either part touches: a box lying across the top of
// another, rotated 45 degrees about the vertical, only its bottom face overlapping.
TEST(Contacts, FindsContactsAwayFromVertices) {
    io::Scene s;
    s.parts.push_back(test::make_part("base", test::make_box_mesh({-0.1, -2, 0}, {0.1, 2, 1})));
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    t.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(std::acos(-1.0) / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t.topRightCorner<3, 1>() = Eigen::Vector3d(0, 0, 1.1);
    s.parts.push_back(
        test::make_part("cross", test::make_box_mesh({-0.1, -2, -0.1}, {0.1, 2, 0.1}), t));
    const Fitted f = fit(s);
    const auto c = pipeline::find_contacts(s, f.frames, f.scale);
    ASSERT_EQ(c.size(), 2u);
    EXPECT_LT(c[0].squared_distance, 1e-10);
    const Eigen::Vector3d p = to_world(s, f, c[0]);
    EXPECT_NEAR(p.z(), 1.0, 1e-6);
    EXPECT_LE(std::abs(p.x()), 0.1 + 1e-6);
    EXPECT_LE(std::abs(p.y()), 0.1 + 1e-6);
}

TEST(Contacts, ChairFixture) {
    const io::Scene s = test::make_box_chair_scene();
    const Fitted f = fit(s);
    const auto contacts = pipeline::find_contacts(s, f.frames, f.scale);
    std::set<std::pair<int, int>> pairs;
    for (const auto& c : contacts) pairs.emplace(c.i, c.j);
    // seat 0 touches legs 1..4 and back 5; nothing else touches.
    std::set<std::pair<int, int>> expected;
    for (int k = 1; k <= 5; ++k) {
        expected.emplace(0, k);
        expected.emplace(k, 0);
    }
    EXPECT_EQ(pairs, expected);
    EXPECT_EQ(contacts.size(), expected.size());
    for (const auto& c : contacts) {
        // Contact points of legs are on their top face, the back's on its bottom face.
        const Eigen::Vector3d w = to_world(s, f, c);
        if (c.i >= 1 && c.i <= 4) EXPECT_NEAR(w.z(), 0.45, 1e-6) << "leg " << c.i;
        if (c.i == 5) EXPECT_NEAR(w.z(), 0.5, 1e-6);
        // Canonical frame, normalized units: inside the part's normalized half-diagonal.
        EXPECT_LE(c.point_i.norm(),
                  0.5 * f.frames[std::size_t(c.i)].extents.norm() / f.scale + 1e-6);
    }
}

// Contacts are in each part's canonical frame, so a kit made of the same parts gives the same
// contact points as the assembly (up to float noise), and thread counts change nothing.
TEST(Contacts, DeterministicAndFrameBound) {
    const io::Scene s = test::make_box_chair_scene();
    const Fitted f = fit(s);
    pipeline::set_thread_count(1);
    const auto one = pipeline::find_contacts(s, f.frames, f.scale);
    pipeline::set_thread_count(0);
    const auto all = pipeline::find_contacts(s, f.frames, f.scale);
    ASSERT_EQ(one.size(), all.size());
    for (std::size_t k = 0; k < one.size(); ++k) {
        EXPECT_EQ(one[k].i, all[k].i);
        EXPECT_EQ(one[k].j, all[k].j);
        EXPECT_TRUE(one[k].point_i == all[k].point_i);
    }
}

}  // namespace
}  // namespace partasm
