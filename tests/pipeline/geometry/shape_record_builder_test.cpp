#include "pipeline/geometry/shape_record_builder.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "io/error.h"
#include "pipeline/batch/batch_driver.h"
#include "tests/pipeline/preprocess_fixtures.h"

namespace partasm::pipeline {
namespace {

RecordOptions small_options() {
    RecordOptions o;
    o.points = 128;
    o.seed = 7;
    return o;
}

TEST(ShapeRecordBuilder, PosesMapCanonicalPointsOntoTheAssembledParts) {
    const io::Scene scene = test::make_chair(3);
    const io::ShapeRecord r = build_shape_record(scene, small_options());
    ASSERT_EQ(r.part_count(), 10u);
    ASSERT_EQ(r.points_per_part(), 128u);
    ASSERT_EQ(r.normals.size(), 10u);
    EXPECT_GT(r.scale, 0.0);
    for (std::size_t i = 0; i < r.part_count(); ++i) {
        const auto row = r.poses.row(static_cast<Eigen::Index>(i));
        const Eigen::Quaterniond q(row(3), row(4), row(5), row(6));
        EXPECT_NEAR(q.norm(), 1.0, 1e-5) << "part " << i;
        EXPECT_GE(row(3), 0.0f) << "qw >= 0 convention, part " << i;
        const Eigen::Vector3d t(row(0), row(1), row(2));
        // Points posed back into the object must lie on the part's own box, in object units.
        const io::Part& part = scene.parts[i];
        const Eigen::Matrix4d world_to_local = part.transform.inverse();
        const Eigen::Vector3d half =
            (part.mesh.positions.colwise().maxCoeff().cast<double>()).transpose();
        double worst = 0;
        for (Eigen::Index k = 0; k < r.points[i].rows(); ++k) {
            const Eigen::Vector3d c = r.points[i].row(k).cast<double>().transpose();
            const Eigen::Vector3d world = (q.toRotationMatrix() * c + t) * r.scale + r.centre;
            const Eigen::Vector3d local = (world_to_local * world.homogeneous()).head<3>();
            // On the surface of the box: inside it, and on at least one face.
            const Eigen::Vector3d d = half - local.cwiseAbs();
            worst = std::max({worst, -d.minCoeff(), std::abs(d.minCoeff())});
        }
        EXPECT_LT(worst, 1e-4) << "part " << part.name << ": posed points off the box surface by "
                               << worst;
    }
}

TEST(ShapeRecordBuilder, FindsEquivalentPartsAndContacts) {
    const io::ShapeRecord r = build_shape_record(test::make_chair(0), small_options());
    const auto& e = r.equivalence;
    // seat, leg x4, back, arm x2, stretcher x2.
    EXPECT_EQ(e[1], e[2]);
    EXPECT_EQ(e[1], e[3]);
    EXPECT_EQ(e[1], e[4]);
    EXPECT_EQ(e[6], e[7]);
    EXPECT_EQ(e[8], e[9]);
    EXPECT_NE(e[0], e[1]);
    EXPECT_NE(e[1], e[6]);
    EXPECT_EQ(e[0], 0) << "ids in order of first appearance";
    // The seat rests on every leg, both ways; two legs do not touch.
    for (std::size_t leg = 1; leg <= 4; ++leg) {
        EXPECT_EQ(r.contacts(r.contact_row(0, leg), 0), 1.0f) << "seat-leg " << leg;
        EXPECT_EQ(r.contacts(r.contact_row(leg, 0), 0), 1.0f) << "leg " << leg << "-seat";
    }
    EXPECT_EQ(r.contacts(r.contact_row(1, 2), 0), 0.0f);
    for (std::size_t i = 0; i < r.part_count(); ++i)
        EXPECT_EQ(r.contacts(r.contact_row(i, i), 0), 0.0f);
    // A contact point of the leg lies on its top face: canonical frame, normalized units.
    const Eigen::Vector3f pt = r.contacts.row(r.contact_row(1, 0)).tail<3>();
    const Eigen::Vector3f ext =
        (r.points[1].colwise().maxCoeff() - r.points[1].colwise().minCoeff());
    EXPECT_LE(pt.norm(), ext.norm()) << "contact point far outside the leg: " << pt.transpose();
}

TEST(ShapeRecordBuilder, IsDeterministicAndSeeded) {
    const io::Scene scene = test::make_chair(1);
    const io::ShapeRecord a = build_shape_record(scene, small_options());
    const io::ShapeRecord b = build_shape_record(scene, small_options());
    for (std::size_t i = 0; i < a.part_count(); ++i)
        EXPECT_MATRIX_NEAR(a.points[i], b.points[i], 0.0);
    EXPECT_MATRIX_NEAR(a.poses, b.poses, 0.0);
    RecordOptions other = small_options();
    other.seed = 8;
    const io::ShapeRecord c = build_shape_record(scene, other);
    EXPECT_GT((a.points[0] - c.points[0]).cwiseAbs().maxCoeff(), 0.0f)
        << "the seed changes the samples";
    EXPECT_MATRIX_NEAR(a.poses, c.poses, 1e-6);
}

TEST(ShapeRecordBuilder, RefusesTooManyPartsInStageParts) {
    io::Scene scene = test::make_chair(0);
    RecordOptions o = small_options();
    o.max_parts = 5;
    try {
        build_shape_record(scene, o);
        FAIL() << "10 parts passed --max-parts 5";
    } catch (const StageError& e) {
        EXPECT_EQ(e.stage(), "parts");
        EXPECT_NE(std::string(e.what()).find("over the limit"), std::string::npos) << e.what();
    }
}

TEST(ShapeRecordBuilder, ReportsAZeroAreaPartWithItsStage) {
    io::Scene scene = test::make_chair(0, 3);
    scene.parts[1].mesh.positions.setZero();
    try {
        build_shape_record(scene, small_options());
        FAIL() << "zero-area part accepted";
    } catch (const StageError& e) {
        EXPECT_EQ(e.stage(), "frames") << e.what();
        EXPECT_EQ(e.kind(), ErrorKind::geometry) << e.what();
    }
}

}  // namespace
}  // namespace partasm::pipeline
