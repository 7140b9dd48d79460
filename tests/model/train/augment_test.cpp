// model/train/augment.h: every augmentation keeps the assembled object as it was.
#include "model/train/augment.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "tests/model/model_fixtures.h"

namespace partasm::model {
namespace {

// Part i's points in normalized object space: R(q) c + t.
io::PointMatrix assembled(const io::ShapeRecord& r, std::size_t i) {
    const Eigen::Quaternionf q(r.poses(i, 3), r.poses(i, 4), r.poses(i, 5), r.poses(i, 6));
    const Eigen::Vector3f t(r.poses(i, 0), r.poses(i, 1), r.poses(i, 2));
    io::PointMatrix out(r.points[i].rows(), 3);
    for (Eigen::Index k = 0; k < out.rows(); ++k)
        out.row(k) = (q.normalized() * Eigen::Vector3f(r.points[i].row(k).transpose()) + t).transpose();
    return out;
}

TEST(Augment, FlipsTurnTheFrameButKeepTheAssembledPointsAndContacts) {
    const io::ShapeRecord r = test::make_shape("s", 5, 40, 3);
    std::mt19937_64 rng(11);
    AugmentOptions o;
    o.flip = 1.0;
    const io::ShapeRecord a = augment_shape(r, o, rng);
    ASSERT_EQ(a.part_count(), r.part_count());
    for (std::size_t i = 0; i < r.part_count(); ++i) {
        // Every part was flipped: its canonical points differ, two axes negated, one kept.
        const Eigen::Array3f ratio = (a.points[i].row(0).array() / r.points[i].row(0).array()).transpose();
        EXPECT_EQ((ratio < 0).count(), 2) << "part " << i;
        EXPECT_NEAR((assembled(a, i) - assembled(r, i)).cwiseAbs().maxCoeff(), 0.0f, 1e-5f) << "part " << i;
        EXPECT_GE(a.poses(i, 3), 0.0f);
        EXPECT_NEAR(Eigen::Vector4f(a.poses.row(i).tail<4>().transpose()).norm(), 1.0f, 1e-5f);
        // A contact point keeps its place in the assembled object.
        for (std::size_t j = 0; j < r.part_count(); ++j) {
            const Eigen::Index row = r.contact_row(i, j);
            if (r.contacts(row, 0) == 0) continue;
            const auto place = [&](const io::ShapeRecord& s) {
                const Eigen::Quaternionf q(s.poses(i, 3), s.poses(i, 4), s.poses(i, 5), s.poses(i, 6));
                return Eigen::Vector3f(q.normalized() * Eigen::Vector3f(s.contacts.row(row).tail<3>().transpose()) +
                                       Eigen::Vector3f(s.poses(i, 0), s.poses(i, 1), s.poses(i, 2)));
            };
            EXPECT_NEAR((place(a) - place(r)).norm(), 0.0f, 1e-5f) << i << "," << j;
        }
    }
    EXPECT_EQ(a.equivalence, r.equivalence);
}

TEST(Augment, ScaleIsOneFactorPerClassAndAxisWithinItsRange) {
    const io::ShapeRecord r = test::make_shape("s", 4, 30, 5);  // parts 0 and 1: one class
    ASSERT_EQ(r.equivalence[0], r.equivalence[1]);
    std::mt19937_64 rng(2);
    AugmentOptions o;
    o.scale = 0.2;
    const io::ShapeRecord a = augment_shape(r, o, rng);
    auto factors = [&](std::size_t i) {
        return Eigen::Array3f((a.points[i].row(3).array() / r.points[i].row(3).array()).transpose());
    };
    EXPECT_TRUE(factors(0).isApprox(factors(1), 1e-5f));  // identical parts stay identical
    EXPECT_TRUE(a.points[0].isApprox(a.points[1]));
    for (std::size_t i = 0; i < r.part_count(); ++i) {
        EXPECT_TRUE((factors(i) >= 0.8f - 1e-5f).all() && (factors(i) <= 1.2f + 1e-5f).all()) << factors(i);
        // The factor is the same for every point of the part.
        const Eigen::Array3f f5 = (a.points[i].row(5).array() / r.points[i].row(5).array()).transpose();
        EXPECT_TRUE(f5.isApprox(factors(i), 1e-4f));
    }
    EXPECT_FALSE(factors(0).isApprox(factors(2), 1e-3f));  // other classes draw their own
    EXPECT_EQ(a.poses, r.poses);
}

TEST(Augment, NoiseHasTheGivenSigmaAndIsDeterministicForASeed) {
    const io::ShapeRecord r = test::make_shape("s", 3, 500, 8);
    AugmentOptions o;
    o.noise = 0.01;
    std::mt19937_64 rng1(4), rng2(4), rng3(5);
    const io::ShapeRecord a = augment_shape(r, o, rng1), b = augment_shape(r, o, rng2), c = augment_shape(r, o, rng3);
    double sum = 0, sum2 = 0;
    long n = 0;
    for (std::size_t i = 0; i < r.part_count(); ++i) {
        EXPECT_EQ(a.points[i], b.points[i]);
        EXPECT_NE(a.points[i], c.points[i]);
        const Eigen::ArrayXXf d = (a.points[i] - r.points[i]).array();
        sum += d.sum();
        sum2 += d.square().sum();
        n += d.size();
    }
    EXPECT_NEAR(sum / n, 0.0, 1e-3);
    EXPECT_NEAR(std::sqrt(sum2 / n), 0.01, 1e-3);
    EXPECT_EQ(a.poses, r.poses);
    EXPECT_EQ(a.contacts, r.contacts);
}

TEST(Augment, NothingAskedLeavesTheRecordAsItIs) {
    const io::ShapeRecord r = test::make_shape("s", 3, 20, 1);
    std::mt19937_64 rng(1);
    const AugmentOptions o;
    EXPECT_FALSE(o.active());
    const io::ShapeRecord a = augment_shape(r, o, rng);
    for (std::size_t i = 0; i < r.part_count(); ++i) EXPECT_EQ(a.points[i], r.points[i]);
    EXPECT_EQ(a.poses, r.poses);
}

}  // namespace
}  // namespace partasm::model
