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
        out.row(k) =
            (q.normalized() * Eigen::Vector3f(r.points[i].row(k).transpose()) + t).transpose();
    return out;
}

// Where part i's contact point with part j lies in the assembled object.
Eigen::Vector3f contact_place(const io::ShapeRecord& s, std::size_t i, std::size_t j) {
    const Eigen::Quaternionf q(s.poses(i, 3), s.poses(i, 4), s.poses(i, 5), s.poses(i, 6));
    return q.normalized() *
               Eigen::Vector3f(s.contacts.row(s.contact_row(i, j)).tail<3>().transpose()) +
           Eigen::Vector3f(s.poses(i, 0), s.poses(i, 1), s.poses(i, 2));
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
        const Eigen::Array3f ratio =
            (a.points[i].row(0).array() / r.points[i].row(0).array()).transpose();
        EXPECT_EQ((ratio < 0).count(), 2) << "part " << i;
        EXPECT_NEAR((assembled(a, i) - assembled(r, i)).cwiseAbs().maxCoeff(), 0.0f, 1e-5f)
            << "part " << i;
        EXPECT_GE(a.poses(i, 3), 0.0f);
        EXPECT_NEAR(Eigen::Vector4f(a.poses.row(i).tail<4>().transpose()).norm(), 1.0f, 1e-5f);
        // A contact point keeps its place in the assembled object.
        for (std::size_t j = 0; j < r.part_count(); ++j) {
            const Eigen::Index row = r.contact_row(i, j);
            if (r.contacts(row, 0) == 0) continue;
            const auto place = [&](const io::ShapeRecord& s) { return contact_place(s, i, j); };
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
        return Eigen::Array3f(
            (a.points[i].row(3).array() / r.points[i].row(3).array()).transpose());
    };
    EXPECT_TRUE(factors(0).isApprox(factors(1), 1e-5f));  // identical parts stay identical
    EXPECT_TRUE(a.points[0].isApprox(a.points[1]));
    for (std::size_t i = 0; i < r.part_count(); ++i) {
        EXPECT_TRUE((factors(i) >= 0.8f - 1e-5f).all() && (factors(i) <= 1.2f + 1e-5f).all())
            << factors(i);
        // The factor is the same for every point of the part.
        const Eigen::Array3f f5 =
            (a.points[i].row(5).array() / r.points[i].row(5).array()).transpose();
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
    const io::ShapeRecord a = augment_shape(r, o, rng1), b = augment_shape(r, o, rng2),
                          c = augment_shape(r, o, rng3);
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

TEST(Augment, MergedPartsKeepTheirPointsWhereTheyWereInAFreshCanonicalFrame) {
    const io::ShapeRecord r =
        test::make_shape("s", 4, 40, 9);  // parts 0, 1 one class; contacts 0-1, 1-2, 2-3
    const io::ShapeRecord m = merge_parts(r, {{0, 1}});
    ASSERT_EQ(m.part_count(), 3u);
    EXPECT_EQ(m.part_names[0], "p0+p1");
    EXPECT_EQ(m.part_names[1], "p2");
    EXPECT_EQ(m.points[0].rows(), 40);
    // The merged part is larger than any old one: the shape is renormalized by k = old scale /
    // new scale (normalized units = file units / scale).
    const float k = float(r.scale / m.scale);
    EXPECT_LT(k, 1.0f);
    // Every point of the merged cloud, posed, is a posed point of one of the members.
    const io::PointMatrix merged = assembled(m, 0) / k, a = assembled(r, 0), b = assembled(r, 1);
    for (Eigen::Index k = 0; k < merged.rows(); ++k) {
        const float da = (a.rowwise() - merged.row(k)).rowwise().norm().minCoeff();
        const float db = (b.rowwise() - merged.row(k)).rowwise().norm().minCoeff();
        EXPECT_LT(std::min(da, db), 1e-4f) << k;
    }
    // A fresh frame: centred on the cloud, axes by decreasing variance.
    const Eigen::RowVector3f mean = m.points[0].colwise().mean();
    EXPECT_LT(mean.norm(), 1e-4f);
    const Eigen::Vector3f var =
        (m.points[0].rowwise() - mean).array().square().colwise().mean().transpose();
    EXPECT_GE(var[0], var[1]);
    EXPECT_GE(var[1], var[2]);
    // Untouched parts as they were; classes renumbered, the merged part a class of its own.
    EXPECT_TRUE(m.points[1].isApprox(r.points[2] * k));
    EXPECT_TRUE(m.poses.row(1).head<3>().isApprox(r.poses.row(2).head<3>() * k));
    EXPECT_EQ(m.poses.row(1).tail<4>(), r.poses.row(2).tail<4>());
    EXPECT_EQ(m.equivalence, (std::vector<std::int32_t>{0, 1, 2}));
    // The merged part touches part 2 (as member 1 did), at the same place in the object.
    ASSERT_EQ(m.contacts(m.contact_row(0, 1), 0), 1.0f);
    const auto place = contact_place;
    EXPECT_LT((place(m, 0, 1) / k - place(r, 1, 2)).norm(), 1e-4f);
    EXPECT_TRUE(m.contacts.row(m.contact_row(1, 0))
                    .tail<3>()
                    .isApprox(r.contacts.row(r.contact_row(2, 1)).tail<3>() * k));
    EXPECT_EQ(m.contacts(m.contact_row(0, 2), 0), 0.0f);  // no member touched part 3
}

TEST(Augment, MergingIsDrawnPerShapeAndNeverLeavesAnEmptyShape) {
    AugmentOptions o;
    o.merge = 1.0;
    int merged = 0;
    for (unsigned seed = 0; seed < 20; ++seed) {
        const io::ShapeRecord r = test::make_shape("s", 5, 30, 40 + seed);
        std::mt19937_64 rng(seed);
        const io::ShapeRecord a = augment_shape(r, o, rng);
        ASSERT_GE(a.part_count(), 1u);
        ASSERT_LE(a.part_count(), r.part_count());
        merged += a.part_count() < r.part_count();
        EXPECT_NO_THROW(io::validate_shape_record(a));
    }
    EXPECT_GT(merged, 5);
}

TEST(Augment, AnObjectTransformMovesEveryPointAndContactByTheMapInFreshFrames) {
    const io::ShapeRecord r = test::make_shape("s", 4, 40, 9);  // contacts 0-1, 1-2, 2-3
    const Eigen::Matrix3d m = Eigen::Vector3d(-1.2, 0.8, 1.1).asDiagonal();  // mirrored, stretched
    const io::ShapeRecord a = transform_object(r, m);
    ASSERT_EQ(a.part_count(), r.part_count());
    // Renormalized to the old largest extent: k = old scale / new scale.
    const float k = float(r.scale / a.scale);
    const auto extent = [](const io::ShapeRecord& s) {
        float e = 0;
        for (const io::PointMatrix& c : s.points)
            e = std::max(e, (c.colwise().maxCoeff() - c.colwise().minCoeff()).maxCoeff());
        return e;
    };
    EXPECT_NEAR(extent(a), extent(r), 1e-5f);
    const Eigen::Matrix3f mf = m.cast<float>();
    for (std::size_t i = 0; i < r.part_count(); ++i) {
        // Point by point (the cloud's order is kept): posed = k M (old posed).
        const io::PointMatrix want = (assembled(r, i) * mf.transpose()) * k;
        EXPECT_LT((assembled(a, i) - want).cwiseAbs().maxCoeff(), 1e-4f) << "part " << i;
        // A canonical frame: centred, axes by decreasing variance, uncorrelated; a proper rotation.
        const Eigen::RowVector3f mean = a.points[i].colwise().mean();
        EXPECT_LT(mean.norm(), 1e-4f);
        const io::PointMatrix d = a.points[i].rowwise() - mean;
        const Eigen::Matrix3f cov = d.transpose() * d / float(d.rows());
        EXPECT_GE(cov(0, 0), cov(1, 1));
        EXPECT_GE(cov(1, 1), cov(2, 2));
        EXPECT_LT(std::abs(cov(0, 1)) + std::abs(cov(0, 2)) + std::abs(cov(1, 2)), 1e-5f);
        EXPECT_GE(a.poses(i, 3), 0.0f);
        for (std::size_t j = 0; j < r.part_count(); ++j) {
            const Eigen::Index row = r.contact_row(i, j);
            ASSERT_EQ(a.contacts(row, 0), r.contacts(row, 0));
            if (r.contacts(row, 0) == 0) continue;
            const auto place = [&](const io::ShapeRecord& s) { return contact_place(s, i, j); };
            EXPECT_LT((place(a) - k * mf * place(r)).norm(), 1e-4f) << i << "," << j;
        }
    }
    EXPECT_EQ(a.equivalence, r.equivalence);
    EXPECT_TRUE(a.normals.empty());
}

TEST(Augment, StretchAndMirrorAreDrawnPerShapeWithinTheirRange) {
    const io::ShapeRecord r = test::make_shape("s", 3, 30, 4);
    AugmentOptions o;
    o.stretch = 0.25;
    o.mirror = 0.5;
    int mirrored = 0;
    for (int seed = 0; seed < 40; ++seed) {
        std::mt19937_64 rng{std::uint64_t(seed)}, again{std::uint64_t(seed)};
        const io::ShapeRecord a = augment_shape(r, o, rng);
        const io::ShapeRecord b = augment_shape(r, o, again);
        ASSERT_EQ(a.points[0], b.points[0]);  // deterministic for a seed
        // The object's axis extents change by at most the stretch range (after renormalizing).
        const auto box = [](const io::ShapeRecord& s) {
            Eigen::Array3f lo = Eigen::Array3f::Constant(1e9f), hi = -lo;
            for (std::size_t i = 0; i < s.part_count(); ++i) {
                const io::PointMatrix p = assembled(s, i);
                lo = lo.min(p.colwise().minCoeff().transpose().array());
                hi = hi.max(p.colwise().maxCoeff().transpose().array());
            }
            return std::pair{lo, hi};
        };
        const auto [lo0, hi0] = box(r);
        const auto [lo1, hi1] = box(a);
        const float k = float(r.scale / a.scale);
        const Eigen::Array3f ratio = (hi1 - lo1) / (k * (hi0 - lo0));
        EXPECT_GE(ratio.minCoeff(), 0.75f - 1e-4f);
        EXPECT_LE(ratio.maxCoeff(), 1.25f + 1e-4f);
        // Mirrored: the posed first point's x changes sign (relative to the y-z stretch).
        const float x0 = assembled(r, 0)(0, 0), x1 = assembled(a, 0)(0, 0) / k;
        if (std::abs(x0) > 1e-2f && x0 * x1 < 0) ++mirrored;
    }
    EXPECT_GT(mirrored, 5);
    EXPECT_LT(mirrored, 35);
}

TEST(Augment, KeptPartsAreASmallerObjectRecentredAndRenormalizedAsPreprocessingWould) {
    const io::ShapeRecord r = test::make_shape("s", 5, 40, 21);  // parts 0, 1: one class
    const std::vector<std::size_t> keep = {1, 3, 4};
    const io::ShapeRecord a = keep_parts(r, keep);
    ASSERT_EQ(a.part_count(), 3u);
    EXPECT_NO_THROW(io::validate_shape_record(a));
    EXPECT_EQ(a.part_names, (std::vector<std::string>{"p1", "p3", "p4"}));
    EXPECT_EQ(a.equivalence, (std::vector<std::int32_t>{0, 1, 2}));  // renumbered
    const auto extent = [](const std::vector<io::PointMatrix>& clouds) {
        float e = 0;
        for (const io::PointMatrix& c : clouds)
            e = std::max(e, (c.colwise().maxCoeff() - c.colwise().minCoeff()).maxCoeff());
        return e;
    };
    EXPECT_NEAR(extent(a.points), extent(r.points), 1e-5f);
    // The kept parts' bounding box is centred on the origin.
    Eigen::Array3f lo = Eigen::Array3f::Constant(1e9f), hi = -lo;
    for (std::size_t k = 0; k < a.part_count(); ++k) {
        const io::PointMatrix p = assembled(a, k);
        lo = lo.min(p.colwise().minCoeff().transpose().array());
        hi = hi.max(p.colwise().maxCoeff().transpose().array());
    }
    EXPECT_LT(((lo + hi) * 0.5f).abs().maxCoeff(), 1e-5f);
    // Same object: each kept part's posed points are the old ones moved and scaled alike, and
    // normalized space maps back to the same file-unit places (x_file = centre + scale x_norm).
    const float k = float(r.scale / a.scale);
    EXPECT_GT(k, 1.0f - 1e-6f);
    for (std::size_t m = 0; m < keep.size(); ++m) {
        const io::PointMatrix before = assembled(r, keep[m]), after = assembled(a, m);
        for (Eigen::Index j = 0; j < before.rows(); j += 7) {
            const Eigen::Vector3d f0 =
                r.centre + r.scale * before.row(j).transpose().cast<double>();
            const Eigen::Vector3d f1 = a.centre + a.scale * after.row(j).transpose().cast<double>();
            EXPECT_LT((f0 - f1).norm(), 1e-4 * r.scale) << "part " << keep[m];
        }
        EXPECT_TRUE(a.poses.row(Eigen::Index(m))
                        .tail<4>()
                        .isApprox(r.poses.row(Eigen::Index(keep[m])).tail<4>()));
    }
    // Contacts among kept parts stay (3-4 touch, scaled with the clouds); 1-3 never touched.
    ASSERT_EQ(a.contacts(a.contact_row(1, 2), 0), 1.0f);
    EXPECT_TRUE(a.contacts.row(a.contact_row(1, 2))
                    .tail<3>()
                    .isApprox(r.contacts.row(r.contact_row(3, 4)).tail<3>() * k, 1e-5f));
    EXPECT_EQ(a.contacts(a.contact_row(0, 1), 0), 0.0f);
}

TEST(Augment, SubAssembliesDropWholeClassesAndKeepAtLeastTwoParts) {
    AugmentOptions o;
    o.drop = 1.0;
    int smaller = 0;
    for (unsigned seed = 0; seed < 30; ++seed) {
        const io::ShapeRecord r = test::make_shape("s", 6, 30, 60 + seed);  // 0, 1 twins
        std::mt19937_64 rng(seed), again(seed);
        const io::ShapeRecord a = augment_shape(r, o, rng);
        EXPECT_EQ(a.part_names, augment_shape(r, o, again).part_names);  // deterministic
        ASSERT_GE(a.part_count(), 2u);
        EXPECT_NO_THROW(io::validate_shape_record(a));
        smaller += a.part_count() < r.part_count();
        const auto has = [&](const std::string& n) {
            return std::find(a.part_names.begin(), a.part_names.end(), n) != a.part_names.end();
        };
        EXPECT_EQ(has("p0"), has("p1")) << "seed " << seed;  // a class goes as a whole
    }
    EXPECT_GT(smaller, 15);
    EXPECT_LT(smaller, 30);  // some draws drop nothing
    // Two-part shapes are never cut.
    const io::ShapeRecord two = test::make_shape("s", 2, 30, 5);
    std::mt19937_64 rng(1);
    EXPECT_EQ(augment_shape(two, o, rng).part_count(), 2u);
}

TEST(Augment, ThickeningGrowsOnlyThinAxesOfWholeClassesAndKeepsThePoses) {
    // Part 0 and 1: one class of legs (long in x); part 2 a board (thin in z); part 3 a cube.
    io::ShapeRecord r = test::make_shape("s", 4, 200, 31);
    std::mt19937 g(5);
    r.points[0] = r.points[1] = test::box_points(Eigen::Vector3f(0.9f, 0.06f, 0.05f), 200, g);
    r.points[2] = test::box_points(Eigen::Vector3f(0.8f, 0.6f, 0.03f), 200, g);
    r.points[3] = test::box_points(Eigen::Vector3f(0.4f, 0.35f, 0.3f), 200, g);
    const auto extents = [](const io::PointMatrix& c) {
        return Eigen::Array3f((c.colwise().maxCoeff() - c.colwise().minCoeff()).transpose());
    };
    AugmentOptions o;
    o.thicken = 2.0;
    int thickened = 0;
    for (unsigned seed = 0; seed < 30; ++seed) {
        std::mt19937_64 rng(seed);
        const io::ShapeRecord a = augment_shape(r, o, rng);
        EXPECT_EQ(a.poses, r.poses);
        EXPECT_EQ(a.points[0], a.points[1]);  // a class stays identical
        for (std::size_t i = 0; i < 4; ++i) {
            const Eigen::Array3f f = extents(a.points[i]) / extents(r.points[i]);
            const Eigen::Array3f e = extents(r.points[i]);
            for (int x = 0; x < 3; ++x) {
                if (e[x] >= 0.3f * e.maxCoeff()) {
                    EXPECT_NEAR(f[x], 1.0f, 1e-5f) << "part " << i << " axis " << x;
                } else {
                    EXPECT_GE(f[x], 1.0f - 1e-5f);
                    EXPECT_LE(f[x], 3.0f + 1e-4f);
                    EXPECT_LE(extents(a.points[i])[x], 0.9f * e.maxCoeff() + 1e-5f);
                    thickened += f[x] > 1.01f;
                }
            }
        }
        EXPECT_TRUE(extents(a.points[3]).isApprox(extents(r.points[3])));  // nothing thin
    }
    EXPECT_GT(thickened, 20);  // about half the classes, 2 thin axes each for the legs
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
