// pipeline/geometry/mirror_completion.h: a part to place takes the free mirror slot of a placed
// twin.
#include "pipeline/geometry/mirror_completion.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <limits>
#include <random>

namespace partasm::pipeline {
namespace {

// n points (a multiple of 8) in a box of full extents `size` about 0, mirror symmetric in each
// axis: n / 8 random points and their seven sign-flipped copies.
io::PointMatrix box_cloud(const Eigen::Vector3f& size, int n, std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 0.5f);
    io::PointMatrix p(n, 3);
    for (int i = 0; i < n / 8; ++i) {
        const Eigen::RowVector3f x =
            Eigen::RowVector3f(u(rng), u(rng), u(rng)).cwiseProduct(size.transpose());
        for (int k = 0; k < 8; ++k)
            p.row(8 * i + k) =
                x.cwiseProduct(Eigen::RowVector3f(k & 1 ? -1 : 1, k & 2 ? -1 : 1, k & 4 ? -1 : 1));
    }
    return p;
}

// An armchair in its data frame (x right, y up, z front): a seat, a back, four legs (one class)
// and two arm rests (one class), each arm a bar along z with a post under its front end, so that
// it is mirror symmetric in its canonical x only. The right arm is the left one mirrored in x
// (its rotation: the left arm's conjugated by the mirror, the identity composed with its own x
// mirror). The left arm is turned slightly about y so that the rotations are not trivial.
io::ShapeRecord armchair() {
    std::mt19937 rng(3);
    io::ShapeRecord r;
    const auto add = [&](const std::string& name, const io::PointMatrix& points, int cls,
                         const Eigen::Vector3f& at, const Eigen::Quaternionf& q) {
        r.part_names.push_back(name);
        r.part_labels.push_back("");
        r.points.push_back(points);
        r.equivalence.push_back(cls);
        r.poses.conservativeResize(r.poses.rows() + 1, 7);
        r.poses.row(r.poses.rows() - 1) << at.x(), at.y(), at.z(), q.w(), q.x(), q.y(), q.z();
    };
    const Eigen::Quaternionf id = Eigen::Quaternionf::Identity();
    add("seat", box_cloud({1.0f, 0.1f, 1.0f}, 64, rng), 0, {0, 0.5f, 0}, id);
    add("back", box_cloud({1.0f, 1.0f, 0.1f}, 64, rng), 1, {0, 1.0f, -0.45f}, id);
    const io::PointMatrix leg = box_cloud({0.1f, 0.5f, 0.1f}, 64, rng);
    add("leg_fl", leg, 2, {-0.45f, 0.25f, 0.45f}, id);
    add("leg_fr", leg, 2, {0.45f, 0.25f, 0.45f}, id);
    add("leg_bl", leg, 2, {-0.45f, 0.25f, -0.45f}, id);
    add("leg_br", leg, 2, {0.45f, 0.25f, -0.45f}, id);
    io::PointMatrix arm(64, 3);
    arm << box_cloud({0.1f, 0.05f, 0.8f}, 32, rng),
        box_cloud({0.1f, 0.3f, 0.1f}, 32, rng).rowwise() + Eigen::RowVector3f(0, -0.15f, 0.35f);
    const Eigen::Quaternionf turn(Eigen::AngleAxisf(0.2f, Eigen::Vector3f::UnitY()));
    add("arm_l", arm, 3, {-0.55f, 0.8f, 0}, turn);
    add("arm_r", arm, 3, {0.55f, 0.8f, 0}, turn.conjugate());
    r.contacts = io::ContactMatrix::Zero(Eigen::Index(r.part_count() * r.part_count()), 4);
    return r;
}

io::PointMatrix posed(const io::ShapeRecord& r, const io::PoseMatrix& poses, std::size_t i) {
    const auto e = Eigen::Index(i);
    const Eigen::Matrix3f R = Eigen::Quaternionf(poses(e, 3), poses(e, 4), poses(e, 5), poses(e, 6))
                                  .normalized()
                                  .toRotationMatrix();
    return ((r.points[i] * R.transpose()).rowwise() + poses.row(e).head<3>()).eval();
}

double chamfer(const io::PointMatrix& a, const io::PointMatrix& b) {
    double s = 0;
    for (const auto* x : {&a, &b}) {
        const io::PointMatrix& y = x == &a ? b : a;
        for (Eigen::Index i = 0; i < x->rows(); ++i)
            s += ((y.rowwise() - x->row(i)).rowwise().squaredNorm()).minCoeff() / double(x->rows());
    }
    return s;
}

TEST(MirrorCompletion, FindsThePlanesThePlacedPartsMirrorAcross) {
    const io::ShapeRecord r = armchair();
    std::vector<bool> placed(r.part_count(), true);
    placed[7] = false;  // the right arm
    const std::vector<MirrorPlane> planes = mirror_planes(r, placed);
    // Left-right: everything but the left arm (whose image is the right arm's place, not yet
    // taken); front-back: everything but the back. Not up-down: only the four legs map onto
    // themselves across their mid-height, 4 of the 7 placed parts, below the default 60 %.
    ASSERT_EQ(planes.size(), 2u);
    EXPECT_EQ(planes[0].axis, 0);
    EXPECT_NEAR(planes[0].offset, 0.0, 1e-6);
    EXPECT_EQ(planes[0].support, 6);
    EXPECT_EQ(planes[1].axis, 2);
    EXPECT_NEAR(planes[1].offset, 0.0, 1e-6);
    EXPECT_EQ(planes[1].support, 6);
    // Asking for every placed part to map leaves no plane, for half of them adds the legs' plane;
    // one placed part is never enough.
    MirrorCompletionOptions all;
    all.min_support = 1.0;
    EXPECT_TRUE(mirror_planes(r, placed, all).empty());
    MirrorCompletionOptions half;
    half.min_support = 0.5;
    const std::vector<MirrorPlane> three = mirror_planes(r, placed, half);
    ASSERT_EQ(three.size(), 3u);
    EXPECT_EQ(three[1].axis, 1);
    EXPECT_NEAR(three[1].offset, 0.25, 1e-6);
    EXPECT_EQ(three[1].support, 4);
    std::vector<bool> one(r.part_count(), false);
    one[0] = true;
    EXPECT_TRUE(mirror_planes(r, one).empty());
}

TEST(MirrorCompletion, AMissingArmTakesItsTwinsMirrorImage) {
    const io::ShapeRecord r = armchair();
    std::vector<bool> placed(r.part_count(), true);
    placed[7] = false;
    // A prediction that put the right arm near the seat's middle, unturned.
    io::PoseMatrix poses = r.poses;
    poses.row(7) << 0.2f, 0.6f, 0.1f, 1, 0, 0, 0;
    ASSERT_GT(chamfer(posed(r, poses, 7), posed(r, r.poses, 7)), 0.01);
    const io::PoseMatrix before = poses;
    EXPECT_EQ(complete_by_mirror(r, placed, poses), 1);
    EXPECT_LT(chamfer(posed(r, poses, 7), posed(r, r.poses, 7)), 1e-10);
    EXPECT_TRUE(poses.topRows(7).isApprox(before.topRows(7)));  // the placed parts stay
    const Eigen::Vector4f q = poses.row(7).tail<4>().transpose();
    EXPECT_NEAR(q.norm(), 1.0f, 1e-5f);
    // Out of reach: the slot is 0.43 from the prediction.
    MirrorCompletionOptions near;
    near.reach = 0.3;
    io::PoseMatrix kept = before;
    EXPECT_EQ(complete_by_mirror(r, placed, kept, near), 0);
    EXPECT_EQ(kept, before);
}

TEST(MirrorCompletion, MissingLegsTakeTheFreeCornersNearestToTheirPredictions) {
    const io::ShapeRecord r = armchair();
    std::vector<bool> placed(r.part_count(), true);
    placed[3] = placed[4] = false;  // the front right and back left legs
    io::PoseMatrix poses = r.poses;
    // Predicted the wrong way round, and both a little off: each takes the free corner nearest
    // to it, leg 3 the back left one, leg 4 the front right one.
    poses.row(3) << -0.3f, 0.3f, -0.3f, 1, 0, 0, 0;
    poses.row(4) << 0.3f, 0.3f, 0.3f, 1, 0, 0, 0;
    EXPECT_EQ(complete_by_mirror(r, placed, poses), 2);
    EXPECT_LT(chamfer(posed(r, poses, 3), posed(r, r.poses, 4)), 1e-10);
    EXPECT_LT(chamfer(posed(r, poses, 4), posed(r, r.poses, 3)), 1e-10);
    // The seat missing too: it has no twin and keeps its prediction; the legs still complete.
    placed[0] = false;
    io::PoseMatrix p2 = r.poses;
    p2.row(0) << 0.1f, 0.4f, 0.0f, 1, 0, 0, 0;
    const Eigen::RowVectorXf seat = p2.row(0);
    EXPECT_EQ(complete_by_mirror(r, placed, p2), 2);
    EXPECT_EQ(Eigen::RowVectorXf(p2.row(0)), seat);
    EXPECT_LT(chamfer(posed(r, p2, 3), posed(r, r.poses, 3)), 1e-10);
    EXPECT_LT(chamfer(posed(r, p2, 4), posed(r, r.poses, 4)), 1e-10);
}

TEST(MirrorCompletion, NothingMovesWithoutAPlacedTwinOrAFreeSlot) {
    io::ShapeRecord r = armchair();
    // Every leg missing: no placed twin for them.
    std::vector<bool> placed(r.part_count(), true);
    for (std::size_t i = 2; i < 6; ++i) placed[i] = false;
    io::PoseMatrix poses = r.poses;
    for (Eigen::Index i = 2; i < 6; ++i) poses.row(i) << 0, 0, 0, 1, 0, 0, 0;
    const io::PoseMatrix before = poses;
    EXPECT_EQ(complete_by_mirror(r, placed, poses), 0);
    EXPECT_EQ(poses, before);
    // Everything placed; masks of another length are left alone.
    std::vector<bool> all(r.part_count(), true);
    EXPECT_EQ(complete_by_mirror(r, all, poses), 0);
    EXPECT_EQ(complete_by_mirror(r, std::vector<bool>(3, false), poses), 0);
    EXPECT_EQ(poses, before);
}

}  // namespace
}  // namespace partasm::pipeline
