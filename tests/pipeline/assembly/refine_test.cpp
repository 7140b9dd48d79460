// pipeline/assembly/refine.h: each step on hand-made poses of box-shaped parts.
#include "pipeline/assembly/refine.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "io/error.h"

namespace partasm::pipeline {
namespace {

// Points on the surface of a box of full extents `size` centred at the canonical origin.
io::PointMatrix box_surface(const Eigen::Vector3f& size, int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    io::PointMatrix p(n, 3);
    for (int i = 0; i < n; ++i) {
        Eigen::Vector3f x(u(rng), u(rng), u(rng));
        x[i % 3] = (i / 3) % 2 ? 0.5f : -0.5f;  // on a face
        p.row(i) = x.cwiseProduct(size).transpose();
    }
    return p;
}

struct Part {
    Eigen::Vector3f size;
    Eigen::Vector3f t;
    Eigen::Quaternionf q = Eigen::Quaternionf::Identity();
    int cls;
};

io::ShapeRecord record_of(const std::vector<Part>& parts, io::PoseMatrix& poses) {
    io::ShapeRecord r;
    poses = io::PoseMatrix::Zero(Eigen::Index(parts.size()), 7);
    for (std::size_t i = 0; i < parts.size(); ++i) {
        r.part_names.push_back("p" + std::to_string(i));
        r.part_labels.push_back("");
        r.points.push_back(box_surface(parts[i].size, 300, 7 + unsigned(i)));
        r.equivalence.push_back(parts[i].cls);
        const Part& p = parts[i];
        poses.row(Eigen::Index(i)) << p.t.x(), p.t.y(), p.t.z(), p.q.w(), p.q.x(), p.q.y(), p.q.z();
    }
    r.poses = poses;
    r.contacts = io::ContactMatrix::Zero(Eigen::Index(parts.size() * parts.size()), 4);
    return r;
}

Eigen::Quaternionf quat(const io::PoseMatrix& p, Eigen::Index i) {
    return {p(i, 3), p(i, 4), p(i, 5), p(i, 6)};
}

TEST(Refine, SnapsRotationsNearAnAxisAlignedOneAndKeepsTheOthers) {
    const Eigen::Quaternionf quarter(Eigen::AngleAxisf(float(M_PI / 2), Eigen::Vector3f::UnitY()));
    const Eigen::Quaternionf near = quarter * Eigen::Quaternionf(Eigen::AngleAxisf(
                                                  0.08f, Eigen::Vector3f(1, 1, 0).normalized()));
    const Eigen::Quaternionf far(Eigen::AngleAxisf(0.70f, Eigen::Vector3f::UnitZ()));  // 40 degrees
    io::PoseMatrix poses;
    const io::ShapeRecord r = record_of(
        {{{0.5f, 0.2f, 0.1f}, {0, 0, 0}, near, 0}, {{0.3f, 0.1f, 0.05f}, {0, 1, 0}, far, 1}},
        poses);
    RefineSummary s;
    const io::PoseMatrix out = refine_poses(r, poses, with_refine_steps("snap"), &s);
    EXPECT_EQ(s.snapped, 1);
    EXPECT_LT(quat(out, 0).angularDistance(quarter), 1e-5f);
    EXPECT_LT(quat(out, 1).angularDistance(far), 1e-5f);
    EXPECT_EQ(out.row(0).head<3>(), poses.row(0).head<3>());  // translations untouched
    RefineOptions wide = with_refine_steps("snap");
    wide.snap_degrees = 45;
    EXPECT_LT(quat(refine_poses(r, poses, wide), 1).angularDistance(Eigen::Quaternionf::Identity()),
              1e-5f);
}

TEST(Refine, ClosesSmallGapsAndLeavesDistantParts) {
    // A thin panel 0.03 above a big one (a gap to close) and a small box 0.3 away (not meant to
    // touch).
    io::PoseMatrix poses;
    const io::ShapeRecord r =
        record_of({{{0.8f, 0.1f, 0.8f}, {0, 0, 0}, Eigen::Quaternionf::Identity(), 0},
                   {{0.4f, 0.05f, 0.4f}, {0, 0.105f, 0}, Eigen::Quaternionf::Identity(), 1},
                   {{0.1f, 0.1f, 0.1f}, {0.75f, 0, 0}, Eigen::Quaternionf::Identity(), 2}},
                  poses);
    RefineSummary s;
    const RefineOptions o = with_refine_steps("contact");
    const io::PoseMatrix out = refine_poses(r, poses, o, &s);
    EXPECT_EQ(s.contacts_closed, 1);
    // The panel's bottom was 0.03 above the big one's top (0.105 - 0.025 - 0.05); it comes down to
    // half the touch distance: 0.105 - (0.03 - 0.008) = 0.083 (sampled points: a few mm either
    // way).
    EXPECT_NEAR(out(1, 1), 0.105f - (0.03f - 0.5f * float(o.contact_touch)), 0.006f);
    EXPECT_LT(out(1, 1), poses(1, 1));
    EXPECT_EQ(out.row(2), poses.row(2));
    EXPECT_EQ(out.row(0), poses.row(0));
}

TEST(Refine, PutsMirrorPairsExactlyMirrorWiseAndCentresLoneParts) {
    io::PoseMatrix poses;
    const io::ShapeRecord r =
        record_of({{{0.1f, 0.5f, 0.1f}, {0.30f, 0.0f, 0.2f}, Eigen::Quaternionf::Identity(), 0},
                   {{0.1f, 0.5f, 0.1f}, {-0.28f, 0.01f, 0.2f}, Eigen::Quaternionf::Identity(), 0},
                   {{0.6f, 0.1f, 0.6f}, {0.01f, 0.3f, 0.0f}, Eigen::Quaternionf::Identity(), 1},
                   {{0.2f, 0.2f, 0.2f}, {0.4f, 0.3f, 0.0f}, Eigen::Quaternionf::Identity(), 2}},
                  poses);
    RefineSummary s;
    const io::PoseMatrix out = refine_poses(r, poses, with_refine_steps("symmetry"), &s);
    EXPECT_EQ(s.symmetrized, 3);
    EXPECT_FLOAT_EQ(out(0, 0), 0.29f);
    EXPECT_FLOAT_EQ(out(1, 0), -0.29f);
    EXPECT_FLOAT_EQ(out(0, 1), 0.005f);
    EXPECT_FLOAT_EQ(out(1, 1), 0.005f);
    EXPECT_FLOAT_EQ(out(2, 0), 0.0f);
    EXPECT_EQ(out.row(3), poses.row(3));  // far from the plane: left where it is
}

TEST(Refine, AlignsClassMatesAlongAxesWhereTheyNearlyAgree) {
    // Three legs of one class (0.05 x 0.4 x 0.05): heights 0, 0.03, 0.05 (one run: all take
    // 0.08 / 3); x 0.3, -0.3, 0.32 (runs {-0.3} and {0.3, 0.32}); z 0, 0.02, 0.12 (runs
    // {0, 0.02} and {0.12}). Two slats (0.6 x 0.02 x 0.04) 0.06 apart along z, within the
    // tolerance but more than half their depth: aligning would put one onto the other, so z stays;
    // their x (0, 0.01) is aligned. A part alone in its class stays.
    io::PoseMatrix poses;
    const Eigen::Vector3f leg(0.05f, 0.4f, 0.05f), slat(0.6f, 0.02f, 0.04f);
    const Eigen::Quaternionf id = Eigen::Quaternionf::Identity();
    const io::ShapeRecord r = record_of({{leg, {0.30f, 0.00f, 0.00f}, id, 0},
                                         {leg, {-0.30f, 0.03f, 0.02f}, id, 0},
                                         {leg, {0.32f, 0.05f, 0.12f}, id, 0},
                                         {{0.6f, 0.05f, 0.6f}, {0.01f, 0.3f, 0.02f}, id, 1},
                                         {slat, {0.00f, 0.1f, 0.30f}, id, 2},
                                         {slat, {0.01f, 0.1f, 0.36f}, id, 2}},
                                        poses);
    RefineSummary s;
    const RefineOptions o = with_refine_steps("align");
    ASSERT_DOUBLE_EQ(o.align_tolerance, 0.08);
    const io::PoseMatrix out = refine_poses(r, poses, o, &s);
    EXPECT_EQ(s.aligned, 5);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(out(i, 1), 0.08f / 3.0f, 1e-6f) << i;
    EXPECT_NEAR(out(0, 0), 0.31f, 1e-6f);
    EXPECT_NEAR(out(2, 0), 0.31f, 1e-6f);
    EXPECT_NEAR(out(1, 0), -0.30f, 1e-6f);
    EXPECT_NEAR(out(0, 2), 0.01f, 1e-6f);
    EXPECT_NEAR(out(1, 2), 0.01f, 1e-6f);
    EXPECT_NEAR(out(2, 2), 0.12f, 1e-6f);
    EXPECT_EQ(out.row(3), poses.row(3));
    EXPECT_NEAR(out(4, 0), 0.005f, 1e-6f);
    EXPECT_NEAR(out(5, 0), 0.005f, 1e-6f);
    EXPECT_EQ(out(4, 2), poses(4, 2));  // the slats stay apart
    EXPECT_EQ(out(5, 2), poses(5, 2));
    EXPECT_EQ(out.block(0, 3, 6, 4), poses.block(0, 3, 6, 4));  // rotations untouched
    RefineOptions tight = o;
    tight.align_tolerance = 0.005;
    EXPECT_EQ(refine_poses(r, poses, tight), poses);
}

TEST(Refine, LowersPartsThatStopShortOfTheFloor) {
    io::PoseMatrix poses;
    const io::ShapeRecord r =
        record_of({{{0.1f, 0.5f, 0.1f}, {0.3f, 0.0f, 0.0f}, Eigen::Quaternionf::Identity(), 0},
                   {{0.1f, 0.5f, 0.1f}, {-0.3f, 0.02f, 0.0f}, Eigen::Quaternionf::Identity(), 0},
                   {{0.7f, 0.1f, 0.7f}, {0.0f, 0.3f, 0.0f}, Eigen::Quaternionf::Identity(), 1}},
                  poses);
    RefineSummary s;
    const io::PoseMatrix out = refine_poses(r, poses, with_refine_steps("floor"), &s);
    EXPECT_EQ(s.floored, 1);
    EXPECT_NEAR(out(1, 1), 0.0f, 1e-6f);
    EXPECT_EQ(out.row(2), poses.row(2));  // the top is far from the floor
    EXPECT_EQ(out, refine_poses(r, poses, with_refine_steps("floor")));  // deterministic
}

TEST(Refine, StepListsParseAndPrint) {
    EXPECT_EQ(refine_steps_text(with_refine_steps("floor,snap")), "snap,floor");
    EXPECT_EQ(refine_steps_text(with_refine_steps("none")), "none");
    EXPECT_FALSE(with_refine_steps("").any());
    EXPECT_TRUE(with_refine_steps("contact").contact);
    EXPECT_EQ(refine_steps_text(with_refine_steps("align,symmetry,snap")), "snap,symmetry,align");
    try {
        with_refine_steps("snap,glue");
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::usage);
        EXPECT_NE(std::string(e.what()).find("'glue'"), std::string::npos) << e.what();
    }
    io::PoseMatrix poses;
    const io::ShapeRecord r =
        record_of({{{0.1f, 0.1f, 0.1f}, {0, 0, 0}, Eigen::Quaternionf::Identity(), 0}}, poses);
    EXPECT_THROW(refine_poses(r, io::PoseMatrix::Zero(2, 7)), Error);
}

}  // namespace
}  // namespace partasm::pipeline
