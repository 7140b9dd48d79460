// The template library (model/engine/template_library.h): descriptors, matching, pruning and the
// library file.
#include "model/engine/template_library.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <random>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/safetensors.h"
#include "tests/model/model_fixtures.h"
#include "tests/support/test_support.h"

namespace partasm::model {
namespace {

namespace fs = std::filesystem;

TEST(TemplateLibrary, DescribesExtentSpreadAndClassSize) {
    io::ShapeRecord r = test::make_shape("s", 3, 8, 1);
    // Part 2: the corners of a 2 x 1 x 0.5 box (extent 2, 1, 0.5; spread half of it).
    io::PointMatrix box(8, 3);
    for (int i = 0; i < 8; ++i)
        box.row(i) << ((i & 1) ? 1.0f : -1.0f), ((i & 2) ? 0.5f : -0.5f),
            ((i & 4) ? 0.25f : -0.25f);
    r.points[2] = box;
    const std::vector<PartDescriptor> d = describe_parts(r, 0);
    ASSERT_EQ(d.size(), 3u);
    EXPECT_TRUE(d[2].extent.isApprox(Eigen::Vector3f(2.0f, 1.0f, 0.5f)));
    EXPECT_TRUE(d[2].spread.isApprox(Eigen::Vector3f(1.0f, 0.5f, 0.25f)));
    EXPECT_TRUE(d[2].offset.isZero(1e-7f));  // symmetric about its box's mid-planes
    EXPECT_EQ(d[0].class_size, 2);  // the twins
    EXPECT_EQ(d[1].class_size, 2);
    EXPECT_EQ(d[2].class_size, 1);
    // Only the first `points` points count: the first two corners differ in x alone.
    EXPECT_TRUE(describe_parts(r, 2)[2].extent.isApprox(Eigen::Vector3f(2.0f, 0.0f, 0.0f)));
    // Three of the eight corners moved to the middle of the x extent (x = 0): the box stays, the
    // centroid moves to the -x side by 3/8 (the three were at x = +1) and the spread shrinks.
    for (int i : {1, 3, 5}) box(i, 0) = 0.0f;
    r.points[2] = box;
    const PartDescriptor one_sided = describe_parts(r, 0)[2];
    EXPECT_TRUE(one_sided.extent.isApprox(Eigen::Vector3f(2.0f, 1.0f, 0.5f)));
    EXPECT_NEAR(one_sided.offset.x(), -0.375f, 1e-6f);
    EXPECT_NEAR(one_sided.offset.y(), 0.0f, 1e-6f);
    EXPECT_NEAR(one_sided.offset.z(), 0.0f, 1e-6f);
}

TEST(TemplateLibrary, AShapeOfTheLibraryFindsItselfInAnyPartOrder) {
    const std::vector<io::ShapeRecord> shapes = test::three_template_shapes();
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64);
    ASSERT_EQ(lib.templates().size(), 3u);
    EXPECT_EQ(lib.max_parts(), 5u);
    EXPECT_EQ(lib.part_count(), 12u);
    const io::ShapeRecord query = io::permute_parts(shapes[1], {3, 0, 4, 2, 1});
    const std::vector<PartDescriptor> parts = describe_parts(query, 64);
    const std::vector<TemplateMatch> best = lib.best(parts, 3);
    ASSERT_EQ(best.size(), 3u);
    EXPECT_EQ(best[0].template_index, 1u);
    EXPECT_NEAR(best[0].cost, 0.0, 1e-6);
    EXPECT_LE(best[0].cost, best[1].cost);
    EXPECT_LE(best[1].cost, best[2].cost);
    // Every part gets its own true pose back (the twins may trade theirs: the same cloud).
    const io::PoseMatrix poses = lib.poses(parts, best[0]);
    for (int i : {0, 2, 3}) EXPECT_TRUE(poses.row(i).isApprox(query.poses.row(i))) << "part " << i;
    // Query parts 1 and 4 are the twins (parts 0 and 1 of the shape).
    const bool same =
        poses.row(1).isApprox(query.poses.row(1)) && poses.row(4).isApprox(query.poses.row(4));
    const bool traded =
        poses.row(1).isApprox(query.poses.row(4)) && poses.row(4).isApprox(query.poses.row(1));
    EXPECT_TRUE(same || traded);
}

TEST(TemplateLibrary, ExtraPartsBorrowTheNearestPartsPose) {
    const std::vector<io::ShapeRecord> shapes = test::three_template_shapes();
    const TemplateLibrary lib = TemplateLibrary::build({&shapes[2]}, 64);  // 3 parts
    const io::ShapeRecord query = shapes[1];                               // 5 parts
    const std::vector<PartDescriptor> parts = describe_parts(query, 64);
    const TemplateMatch m = lib.match(parts, 0);
    ASSERT_EQ(m.assignment.size(), 5u);
    EXPECT_EQ(std::count(m.assignment.begin(), m.assignment.end(), -1), 2);
    // A kit part without a partner costs unmatched_weight x its extents.
    RetrievalOptions o;
    o.unmatched_weight = 3.0;
    TemplateLibrary heavier = lib;
    heavier.set_options(o);
    EXPECT_GT(heavier.match(parts, 0).cost, m.cost);
    const io::PoseMatrix poses = lib.poses(parts, m);
    for (int i = 0; i < 5; ++i) {
        bool found = false;
        for (int j = 0; j < 3; ++j) found = found || poses.row(i).isApprox(shapes[2].poses.row(j));
        EXPECT_TRUE(found) << "part " << i << " has a pose of no template part";
    }
}

TEST(TemplateLibrary, AssembledCentreIsTheCentreOfThePosedPointsBox) {
    io::ShapeRecord r = test::make_shape("x", 2, 8, 4);
    // Part 0: points along canonical x in [-1, 3], turned a quarter about z (x -> y) and moved.
    r.points[0] = io::PointMatrix::Zero(8, 3);
    for (Eigen::Index k = 0; k < 8; ++k) r.points[0](k, 0) = -1.0f + 4.0f * float(k) / 7.0f;
    const Eigen::Quaternionf q(Eigen::AngleAxisf(1.5707963f, Eigen::Vector3f::UnitZ()));
    r.poses.row(0) << 1, 2, 3, q.w(), q.x(), q.y(), q.z();
    // Part 1: one point at the origin of its frame, left where its pose puts it.
    r.points[1] = io::PointMatrix::Zero(8, 3);
    r.poses.row(1) << -1, 0, 7, 1, 0, 0, 0;
    // x in [-1, 1], y in [0, 2 + 3] (part 1 at y = 0), z in [3, 7].
    EXPECT_TRUE(assembled_centre(r, r.poses, 0).isApprox(Eigen::Vector3f(0, 2.5f, 5), 1e-5f));
    // Only the first `points` points count: part 0's first two span x' in [-1, -3/7], so y in
    // [0, 2 - 3/7].
    EXPECT_TRUE(assembled_centre(r, r.poses, 2)
                    .isApprox(Eigen::Vector3f(0, 0.5f * (2 - 3.0f / 7), 5), 1e-5f));
}

TEST(TemplateLibrary, LentPosesAreMovedSoTheKitSitsWhereTheTemplateSits) {
    const std::vector<io::ShapeRecord> shapes = test::three_template_shapes();
    RetrievalOptions o;
    o.stretch = 0.0;  // the centring alone (the stretch: the test below)
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64, o);
    // A template's own shape gets its poses back exactly.
    for (std::size_t t = 0; t < shapes.size(); ++t) {
        const std::vector<PartDescriptor> parts = describe_parts(shapes[t], 64);
        EXPECT_TRUE(
            lib.centred_poses(shapes[t], parts, lib.match(parts, t)).isApprox(shapes[t].poses));
        EXPECT_TRUE(
            lib.templates()[t].centre.isApprox(assembled_centre(shapes[t], shapes[t].poses, 64)));
    }
    // A kit like shape a whose first part is half as long again along its canonical x: its box
    // grows on one side, and the poses move as one to put its centre back on the template's.
    io::ShapeRecord kit = shapes[0];
    for (Eigen::Index k = 0; k < kit.points[0].rows(); ++k) kit.points[0](k, 0) *= 1.5f;
    kit.points[3].col(1) = kit.points[3].col(1) * 2.0f;
    const std::vector<PartDescriptor> parts = describe_parts(kit, 64);
    const TemplateMatch m = lib.match(parts, 0);
    const io::PoseMatrix lent = lib.poses(parts, m), centred = lib.centred_poses(kit, parts, m);
    EXPECT_TRUE(assembled_centre(kit, centred, 64).isApprox(lib.templates()[0].centre, 1e-5f));
    const Eigen::RowVector3f shift = centred.row(0).head<3>() - lent.row(0).head<3>();
    EXPECT_GT(shift.norm(), 1e-3f);  // it did move
    for (Eigen::Index i = 0; i < lent.rows(); ++i) {
        EXPECT_TRUE((centred.row(i).head<3>() - lent.row(i).head<3>()).isApprox(shift, 1e-5f)) << i;
        EXPECT_TRUE(centred.row(i).tail<4>().isApprox(lent.row(i).tail<4>()))
            << i;  // rotations kept
    }
}

TEST(TemplateLibrary, LentPositionsStretchToTheKitsPartSizes) {
    const std::vector<io::ShapeRecord> shapes = {test::little_table("table", 1.0f)};
    const auto legs_apart = [&](const io::ShapeRecord& kit, double stretch) {
        RetrievalOptions o;
        o.stretch = stretch;
        const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64, o);
        const std::vector<PartDescriptor> parts = describe_parts(kit, 64);
        const TemplateMatch m = lib.match(parts, 0);
        EXPECT_EQ(m.assignment[0], 0);  // top to top, whatever the lengths
        const io::PoseMatrix p = lib.centred_poses(kit, parts, m);
        EXPECT_TRUE(assembled_centre(kit, p, 64).isApprox(lib.templates()[0].centre, 1e-5f));
        for (Eigen::Index i = 0; i < 3; ++i) {
            EXPECT_TRUE(p.row(i).tail<4>().isApprox(kit.poses.row(i).tail<4>()));  // rotations kept
            // Along y and z the kit's parts are the template's: nothing moves there.
            EXPECT_NEAR(p(i, 1) - p(1, 1), kit.poses(i, 1) - kit.poses(1, 1), 1e-5f) << i;
            EXPECT_NEAR(p(i, 2), shapes[0].poses(i, 2) + (p(1, 2) - shapes[0].poses(1, 2)), 1e-5f);
        }
        return double(std::abs(p(1, 0) - p(2, 0)));
    };
    ASSERT_GT(RetrievalOptions{}.stretch, 0.0);
    // The template's own shape: its poses exactly.
    {
        const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64);
        const std::vector<PartDescriptor> parts = describe_parts(shapes[0], 64);
        EXPECT_EQ(lib.centred_poses(shapes[0], parts, lib.match(parts, 0)), shapes[0].poses);
    }
    // A top half as long again: the legs go further apart by f^stretch, f the least-squares
    // ratio of the paired parts' x extents (the legs' are the template's).
    const io::ShapeRecord kit = test::little_table("kit", 1.5f);
    const std::vector<PartDescriptor> k = describe_parts(kit, 64),
                                      t = describe_parts(shapes[0], 64);
    double num = 0, den = 0;
    for (int i = 0; i < 3; ++i) {
        num += double(k[i].extent.x() * t[i].extent.x());
        den += double(t[i].extent.x() * t[i].extent.x());
    }
    const double f = num / den;
    ASSERT_GT(f, 1.4);
    EXPECT_NEAR(legs_apart(kit, 0.0), 1.8, 1e-5);
    EXPECT_NEAR(legs_apart(kit, 1.0), 1.8 * f, 1e-4);
    EXPECT_NEAR(legs_apart(kit, 0.75), 1.8 * std::pow(f, 0.75), 1e-4);
    // Ten times as long: the factor stops at kStretchLimit.
    EXPECT_NEAR(legs_apart(test::little_table("long", 10.0f), 1.0), 1.8 * kStretchLimit, 1e-4);

    // The exponent goes through the files; a library file without it (made before it) stretches
    // nothing; a negative one is refused.
    test::TempDir dir;
    RetrievalOptions o;
    o.stretch = 0.5;
    TemplateLibrary::build(test::record_pointers(shapes), 64, o)
        .save((dir.path() / "lib").string());
    EXPECT_DOUBLE_EQ(TemplateLibrary::load((dir.path() / "lib").string()).options().stretch, 0.5);
    nlohmann::json info =
        nlohmann::json::parse(io::read_file((dir.path() / "lib" / "model.json").string()));
    ASSERT_TRUE(info["options"].contains("stretch"));
    info["options"].erase("stretch");
    EXPECT_DOUBLE_EQ(retrieval_options_from_json(info["options"]).stretch, 0.0);
    info["options"]["stretch"] = -0.5;
    EXPECT_THROW(retrieval_options_from_json(info["options"]), Error);
}

// RetrievalOptions::orient: a kit part whose canonical frame is turned against its template
// part's (its axes ordered or directed otherwise) gets the copied rotation turned back; a part
// alike every way is left as copied.
TEST(TemplateLibrary, CopiedRotationsTurnWhereTheKitsFrameIsTurned) {
    // The table's top with a block at its +x end, so that no half turn maps it onto itself.
    io::ShapeRecord table = test::little_table("table", 1.0f);
    std::mt19937 rng(4);
    const io::PointMatrix block = test::box_points(Eigen::Vector3f(0.3f, 0.3f, 0.3f), 16, rng);
    for (Eigen::Index i = 0; i < 16; ++i)
        table.points[0].row(i) = block.row(i) + Eigen::RowVector3f(0.8f, 0.2f, 0.0f);
    const std::vector<io::ShapeRecord> shapes = {table};
    // The kit: the same table, its top's canonical frame turned by a quarter turn about y (the
    // points Q p, the true rotation Q^T, so that it assembles to the same table); one leg sampled
    // anew, a box like its template part every way.
    io::ShapeRecord kit = table;
    const Eigen::Matrix3f Q =
        Eigen::AngleAxisf(float(M_PI / 2), Eigen::Vector3f::UnitY()).toRotationMatrix();
    kit.points[0] = (table.points[0] * Q.transpose()).eval();
    const Eigen::Quaternionf truth(Eigen::Matrix3f(Q.transpose()));
    kit.poses.row(0).tail<4>() << truth.w(), truth.x(), truth.y(), truth.z();
    std::mt19937 other(77);
    const Eigen::Vector3f leg_box(0.1f, 1.0f, 0.1f);
    kit.points[1] = test::box_points(leg_box, 64, other);

    const auto lent_top = [&](double orient) {
        RetrievalOptions o;
        o.orient = orient;
        const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64, o);
        EXPECT_TRUE(lib.has_clouds());
        const std::vector<PartDescriptor> parts = describe_parts(kit, 64);
        const TemplateMatch m = lib.match(parts, 0);
        EXPECT_EQ(m.assignment, (std::vector<int>{0, 1, 2}));
        const io::PoseMatrix p = lib.centred_poses(kit, parts, m);
        // The legs keep their copied rotations, or, the resampled one, turn by one of its box's
        // symmetries (its 0.1 x 1 x 0.1 box onto itself), which moves no part of it.
        EXPECT_TRUE(p.row(2).tail<4>().isApprox(table.poses.row(2).tail<4>(), 1e-6f));
        const Eigen::Matrix3f leg =
            Eigen::Quaternionf(p(1, 3), p(1, 4), p(1, 5), p(1, 6)).toRotationMatrix();
        EXPECT_TRUE((leg.cwiseAbs() * leg_box).isApprox(leg_box, 1e-5f)) << leg;
        return Eigen::Quaternionf(p(0, 3), p(0, 4), p(0, 5), p(0, 6));
    };
    ASSERT_GT(RetrievalOptions{}.orient, 0.0);
    // Unturned, the copied rotation (the identity) leaves the top a quarter turn off; turned, it
    // is the truth.
    EXPECT_GT(lent_top(0.0).angularDistance(truth), 1.5f);
    EXPECT_LT(lent_top(RetrievalOptions{}.orient).angularDistance(truth), 1e-4f);
    EXPECT_TRUE(best_turn(kit.points[0], table.points[0], 0.7).isApprox(Q.transpose(), 1e-6f));
    EXPECT_TRUE(best_turn(kit.points[0], table.points[0], 0.0).isIdentity());
    EXPECT_TRUE((best_turn(kit.points[1], table.points[1], 0.7).cwiseAbs() * leg_box)
                    .isApprox(leg_box, 1e-5f));
    // The template's own shape: its poses exactly.
    {
        const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64);
        const std::vector<PartDescriptor> parts = describe_parts(table, 64);
        EXPECT_EQ(lib.centred_poses(table, parts, lib.match(parts, 0)), table.poses);
    }

    // The clouds and the margin go through the files; a file without the key turns nothing, a
    // negative margin is refused, and parts of fewer points than kept write no clouds.
    test::TempDir dir;
    RetrievalOptions o;
    o.orient = 0.5;
    TemplateLibrary::build(test::record_pointers(shapes), 64, o)
        .save((dir.path() / "lib").string());
    const TemplateLibrary loaded = TemplateLibrary::load((dir.path() / "lib").string());
    EXPECT_DOUBLE_EQ(loaded.options().orient, 0.5);
    ASSERT_TRUE(loaded.has_clouds());
    EXPECT_EQ(loaded.templates()[0].clouds[0],
              table.points[0].topRows(kTemplateCloudPoints).eval());
    {
        const std::vector<PartDescriptor> parts = describe_parts(kit, 64);
        const io::PoseMatrix p = loaded.centred_poses(kit, parts, loaded.match(parts, 0));
        EXPECT_LT(Eigen::Quaternionf(p(0, 3), p(0, 4), p(0, 5), p(0, 6)).angularDistance(truth),
                  1e-4f);
    }
    nlohmann::json info =
        nlohmann::json::parse(io::read_file((dir.path() / "lib" / "model.json").string()));
    ASSERT_TRUE(info["options"].contains("orient"));
    info["options"].erase("orient");
    EXPECT_DOUBLE_EQ(retrieval_options_from_json(info["options"]).orient, 0.0);
    info["options"]["orient"] = -0.5;
    EXPECT_THROW(retrieval_options_from_json(info["options"]), Error);
    const std::vector<io::ShapeRecord> sparse = {test::make_shape("few", 3, 16, 2)};
    TemplateLibrary::build(test::record_pointers(sparse), 16).save((dir.path() / "few").string());
    EXPECT_FALSE(TemplateLibrary::load((dir.path() / "few").string()).has_clouds());
}

TEST(TemplateLibrary, ACategoryDrawsOnlyItsTemplates) {
    const std::vector<io::ShapeRecord> shapes =
        test::three_template_shapes("chair", "table", "chair");
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64);
    EXPECT_EQ(lib.categories(), (std::vector<std::string>{"chair", "table"}));
    EXPECT_TRUE(lib.has_category("table"));
    EXPECT_FALSE(lib.has_category("sofa"));
    // Shape b, a table, looked for among the chairs: the two chairs, cheapest first, as they
    // come out of the whole library's ranking.
    const std::vector<PartDescriptor> parts = describe_parts(shapes[1], 64);
    const std::vector<TemplateMatch> all = lib.best(parts, 3);
    ASSERT_EQ(all.size(), 3u);
    EXPECT_EQ(all[0].template_index, 1u);
    const std::vector<TemplateMatch> chairs = lib.best(parts, 3, "chair");
    ASSERT_EQ(chairs.size(), 2u);
    EXPECT_EQ(chairs[0].template_index, all[1].template_index);
    EXPECT_EQ(chairs[1].template_index, all[2].template_index);
    EXPECT_DOUBLE_EQ(chairs[0].cost, all[1].cost);
    EXPECT_TRUE(lib.best(parts, 3, "sofa").empty());
}

TEST(TemplateLibrary, AShapesOwnTemplateIsFoundByItsDataSetAndCanBeLeftOut) {
    test::TempDir dir;
    const std::vector<io::ShapeRecord> shapes = test::three_template_shapes();
    const TemplateLibrary built = TemplateLibrary::build(test::record_pointers(shapes), 64);
    // Built in memory, it knows no data sets.
    EXPECT_FALSE(built.holds_dataset("aaa"));
    EXPECT_FALSE(built.template_of("a", "aaa").has_value());
    // Shapes a and b from one data set, c from another, as `partasm templates` lists them.
    const fs::path out = dir.path() / "lib";
    built.save(out.string(), {{"sources",
                               {{{"path", "d1"}, {"manifest_sha256", "aaa"}, {"shapes", 2}},
                                {{"path", "d2"}, {"manifest_sha256", "bbb"}, {"shapes", 1}}}}});
    const TemplateLibrary lib = TemplateLibrary::load(out.string());
    EXPECT_TRUE(lib.holds_dataset("aaa"));
    EXPECT_TRUE(lib.holds_dataset("bbb"));
    EXPECT_FALSE(lib.holds_dataset("ccc"));
    EXPECT_EQ(lib.template_of("a", "aaa"), std::optional<std::size_t>(0));
    EXPECT_EQ(lib.template_of("b", "aaa"), std::optional<std::size_t>(1));
    EXPECT_EQ(lib.template_of("c", "bbb"), std::optional<std::size_t>(2));
    // The same id from another data set is another shape.
    EXPECT_FALSE(lib.template_of("c", "aaa").has_value());
    EXPECT_FALSE(lib.template_of("a", "bbb").has_value());

    // Left out, shape a's own template does not compete: the others keep their order and costs.
    const std::vector<PartDescriptor> parts = describe_parts(shapes[0], 64);
    const std::vector<TemplateMatch> all = lib.best(parts, 3);
    ASSERT_EQ(all.size(), 3u);
    EXPECT_EQ(all[0].template_index, 0u);
    EXPECT_DOUBLE_EQ(all[0].cost, 0.0);
    const std::vector<TemplateMatch> others = lib.best(parts, 3, "", lib.template_of("a", "aaa"));
    ASSERT_EQ(others.size(), 2u);
    EXPECT_EQ(others[0].template_index, all[1].template_index);
    EXPECT_EQ(others[1].template_index, all[2].template_index);
    EXPECT_DOUBLE_EQ(others[0].cost, all[1].cost);
    // With k = 1 the pruning bound is the next template's, not the left-out one's.
    const std::vector<TemplateMatch> one = lib.best(parts, 1, "", std::size_t(0));
    ASSERT_EQ(one.size(), 1u);
    EXPECT_EQ(one[0].template_index, all[1].template_index);

    // Sources that do not account for every template, in order, name no data set.
    for (const nlohmann::json& sources :
         {nlohmann::json{{{"manifest_sha256", "aaa"}, {"shapes", 2}}},
          nlohmann::json{{{"manifest_sha256", "aaa"}, {"shapes", 4}}},
          nlohmann::json{{{"manifest_sha256", "aaa"}}, {{"manifest_sha256", "bbb"}, {"shapes", 3}}},
          // Counts that reach the template count only by wrapping around.
          nlohmann::json{{{"manifest_sha256", "aaa"}, {"shapes", ~std::uint64_t(0)}},
                         {{"manifest_sha256", "bbb"}, {"shapes", 4}}},
          nlohmann::json("aaa")}) {
        const fs::path bad = dir.path() / "bad";
        built.save(bad.string(), {{"sources", sources}});
        const TemplateLibrary b = TemplateLibrary::load(bad.string());
        EXPECT_FALSE(b.holds_dataset("aaa")) << sources.dump();
        EXPECT_FALSE(b.template_of("a", "aaa").has_value()) << sources.dump();
    }
}

// The library saved in `dir` read without its tensor `name`: as a library written before that
// tensor existed reads.
TemplateLibrary load_without_tensor(const fs::path& dir, const std::string& name) {
    io::SafetensorsFile weights =
        io::decode_safetensors(io::read_file((dir / "templates.safetensors").string()));
    weights.tensors.erase(
        std::remove_if(weights.tensors.begin(), weights.tensors.end(),
                       [&](const io::NamedTensor& t) { return t.name == name; }),
        weights.tensors.end());
    const nlohmann::json info = nlohmann::json::parse(io::read_file((dir / "model.json").string()));
    return TemplateLibrary::parse(info, weights, "model.json", "weights");
}

TEST(TemplateLibrary, RealSizeSeparatesDesignsOfLikeProportions) {
    // Two templates of the same proportions (descriptors alike), 1 m and 2 m: a table and a bed.
    std::vector<io::ShapeRecord> shapes = {test::make_shape("small", 4, 64, 1),
                                           test::make_shape("large", 4, 64, 1)};
    shapes[0].scale = 1.0;
    shapes[1].scale = 2.0;
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64);
    ASSERT_FLOAT_EQ(lib.templates()[1].scale, 2.0f);
    const std::vector<PartDescriptor> parts = describe_parts(shapes[1], 64);
    const double w = RetrievalOptions{}.scale_weight;
    ASSERT_GT(w, 0.0);
    // Size unknown: a tie, which library order breaks.
    EXPECT_EQ(lib.best(parts, 1)[0].template_index, 0u);
    EXPECT_DOUBLE_EQ(lib.scale_cost(4, 0.0, 1), 0.0);
    // A 2 m kit copies the 2 m design; it pays w per part per unit of |ln ratio| for the other.
    const std::vector<TemplateMatch> m = lib.best(parts, 2, "", std::nullopt, 2.0);
    ASSERT_EQ(m.size(), 2u);
    EXPECT_EQ(m[0].template_index, 1u);
    EXPECT_NEAR(m[0].cost, 0.0, 1e-12);
    EXPECT_NEAR(m[1].cost, w * 4 * std::log(2.0), 1e-9);
    EXPECT_EQ(lib.best(parts, 1, "", std::nullopt, 1.1)[0].template_index, 0u);
    // Past a ratio of 8 both pay the cap: a kit in the wrong units is matched by shape alone.
    EXPECT_NEAR(lib.scale_cost(4, 100.0, 0), w * 4 * kScaleRatioCap, 1e-9);
    EXPECT_DOUBLE_EQ(lib.scale_cost(4, 100.0, 0), lib.scale_cost(4, 100.0, 1));
    EXPECT_EQ(lib.best(parts, 1, "", std::nullopt, 100.0)[0].template_index, 0u);
    // The weight 0 turns it off.
    RetrievalOptions off;
    off.scale_weight = 0.0;
    const TemplateLibrary plain = TemplateLibrary::build(test::record_pointers(shapes), 64, off);
    EXPECT_EQ(plain.best(parts, 1, "", std::nullopt, 2.0)[0].template_index, 0u);

    // The scales and the weight go through the files; a library without the tensor (written
    // before it existed) knows no sizes.
    test::TempDir dir;
    RetrievalOptions o;
    o.scale_weight = 0.2;
    const TemplateLibrary custom = TemplateLibrary::build(test::record_pointers(shapes), 64, o);
    custom.save((dir.path() / "lib").string());
    const TemplateLibrary back = TemplateLibrary::load((dir.path() / "lib").string());
    EXPECT_FLOAT_EQ(back.templates()[0].scale, 1.0f);
    EXPECT_FLOAT_EQ(back.templates()[1].scale, 2.0f);
    EXPECT_DOUBLE_EQ(back.options().scale_weight, 0.2);
    const TemplateLibrary old = load_without_tensor(dir.path() / "lib", "scales");
    nlohmann::json info =
        nlohmann::json::parse(io::read_file((dir.path() / "lib" / "model.json").string()));
    EXPECT_FLOAT_EQ(old.templates()[1].scale, 0.0f);
    EXPECT_DOUBLE_EQ(old.scale_cost(4, 2.0, 0), 0.0);
    EXPECT_EQ(old.best(parts, 1, "", std::nullopt, 2.0)[0].template_index, 0u);
    // A negative weight is refused.
    info["options"]["scale_weight"] = -1;
    EXPECT_THROW(retrieval_options_from_json(info["options"]), Error);
}

TEST(TemplateLibrary, OffsetsSeparateOneSidedPartsFromSymmetricOnes) {
    // Two one-part templates of one box (2 x 1 x 0.5), the second with its points gathered at
    // the +x side (a tapered leg, a shade), the first symmetric; the spread is not compared
    // here, so only the offsets tell them apart.
    const auto shape_of = [](const std::string& id, float gather) {
        io::ShapeRecord r = test::make_shape(id, 1, 64, 1);
        for (int i = 0; i < 64; ++i) {
            const float x = (i % 8 == 0) ? -1.0f : (i % 8 == 1) ? 1.0f : gather;
            r.points[0].row(i) << x, ((i & 2) ? 0.5f : -0.5f), ((i & 4) ? 0.25f : -0.25f);
        }
        return r;
    };
    const std::vector<io::ShapeRecord> shapes = {shape_of("symmetric", 0.0f),
                                                 shape_of("one-sided", 0.9f)};
    RetrievalOptions o;
    o.spread_weight = 0.0;
    ASSERT_GT(o.offset_weight, 0.0);
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64, o);
    ASSERT_TRUE(lib.has_offsets());
    // Mirrored (the canonical x axis the other way) it is the same part: magnitudes compare.
    io::ShapeRecord mirrored = shapes[1];
    mirrored.points[0].col(0) *= -1.0f;
    const std::vector<PartDescriptor> kit = describe_parts(mirrored, 64);
    ASSERT_LT(kit[0].offset.x(), -0.5f);
    std::vector<TemplateMatch> m = lib.best(kit, 2);
    EXPECT_EQ(m[0].template_index, 1u);
    EXPECT_NEAR(m[0].cost, 0.0, 1e-6);
    const double gap =
        std::abs(describe_parts(shapes[0], 64)[0].offset.x()) - std::abs(kit[0].offset.x());
    EXPECT_NEAR(m[1].cost, o.offset_weight * std::abs(gap), 1e-5);
    // Weight 0: a tie, which library order breaks.
    RetrievalOptions off = o;
    off.offset_weight = 0.0;
    EXPECT_EQ(TemplateLibrary::build(test::record_pointers(shapes), 64, off)
                  .best(kit, 1)[0]
                  .template_index,
              0u);

    // The offsets and the weight go through the files; a library without the tensor (written
    // before it existed) compares none, whatever its weight.
    test::TempDir dir;
    lib.save((dir.path() / "lib").string());
    const TemplateLibrary back = TemplateLibrary::load((dir.path() / "lib").string());
    EXPECT_TRUE(back.has_offsets());
    EXPECT_DOUBLE_EQ(back.options().offset_weight, o.offset_weight);
    EXPECT_TRUE(back.templates()[1].parts[0].offset.isApprox(lib.templates()[1].parts[0].offset));
    EXPECT_EQ(back.best(kit, 1)[0].template_index, 1u);
    const TemplateLibrary old = load_without_tensor(dir.path() / "lib", "offsets");
    nlohmann::json info =
        nlohmann::json::parse(io::read_file((dir.path() / "lib" / "model.json").string()));
    EXPECT_FALSE(old.has_offsets());
    m = old.best(kit, 2);
    EXPECT_EQ(m[0].template_index, 0u);
    EXPECT_DOUBLE_EQ(m[0].cost, m[1].cost);
    // Saved again it stays without offsets (none are known).
    old.save((dir.path() / "old").string());
    EXPECT_FALSE(TemplateLibrary::load((dir.path() / "old").string()).has_offsets());
    // A negative weight is refused.
    info["options"]["offset_weight"] = -1;
    EXPECT_THROW(retrieval_options_from_json(info["options"]), Error);
}

TEST(TemplateLibrary, RequestOnlyCategoriesCompeteOnlyWhenAskedFor) {
    const std::vector<io::ShapeRecord> shapes =
        test::three_template_shapes("chair", "other", "chair");
    RetrievalOptions o;
    o.request_only = {"other"};
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64, o);
    EXPECT_TRUE(lib.request_only("other"));
    EXPECT_FALSE(lib.request_only("chair"));
    EXPECT_TRUE(lib.has_category("other"));
    // Shape b, the "other" template's own shape: without a category it meets only the chairs,
    // ranked as they rank among every template; asked for, "other" finds itself.
    const std::vector<PartDescriptor> parts = describe_parts(shapes[1], 64);
    const std::vector<TemplateMatch> every =
        TemplateLibrary::build(test::record_pointers(shapes), 64).best(parts, 3);
    ASSERT_EQ(every.size(), 3u);
    ASSERT_EQ(every[0].template_index, 1u);
    const std::vector<TemplateMatch> plain = lib.best(parts, 3);
    ASSERT_EQ(plain.size(), 2u);
    EXPECT_EQ(plain[0].template_index, every[1].template_index);
    EXPECT_EQ(plain[1].template_index, every[2].template_index);
    const std::vector<TemplateMatch> asked = lib.best(parts, 3, "other");
    ASSERT_EQ(asked.size(), 1u);
    EXPECT_EQ(asked[0].template_index, 1u);
    EXPECT_NEAR(asked[0].cost, 0.0, 1e-9);
    EXPECT_EQ(lib.best(parts, 3, "chair").size(), 2u);
}

TEST(TemplateLibrary, RequestOnlyTemplatesCompeteAtTheirCostWithoutACategory) {
    const std::vector<io::ShapeRecord> shapes =
        test::three_template_shapes("chair", "other", "chair");
    // Shape b is the "other" template's own shape (match cost 0); the two chairs cost more.
    const std::vector<PartDescriptor> parts = describe_parts(shapes[1], 64);
    const std::vector<TemplateMatch> every =
        TemplateLibrary::build(test::record_pointers(shapes), 64).best(parts, 3);
    ASSERT_EQ(every.size(), 3u);
    ASSERT_EQ(every[0].template_index, 1u);
    const double per_part = 1.0 / double(parts.size());
    const double c1 = every[1].cost, c2 = every[2].cost;
    ASSERT_LT(c1, c2);
    // Held back by less than the nearest chair's cost it still comes first, by more than the
    // farther chair's last, in between second; its reported cost is its match cost, 0.
    for (const auto& [cost, place] :
         {std::pair{0.5 * c1 * per_part, 0}, std::pair{0.5 * (c1 + c2) * per_part, 1},
          std::pair{2.0 * c2 * per_part, 2}}) {
        RetrievalOptions o;
        o.request_only = {"other"};
        o.request_only_cost = cost;
        const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64, o);
        const std::vector<TemplateMatch> plain = lib.best(parts, 3);
        ASSERT_EQ(plain.size(), 3u) << cost;
        EXPECT_EQ(plain[std::size_t(place)].template_index, 1u) << cost;
        EXPECT_NEAR(plain[std::size_t(place)].cost, 0.0, 1e-9);
        // The pruned search keeps the first as an exhaustive one would.
        EXPECT_EQ(lib.best(parts, 1)[0].template_index, plain[0].template_index) << cost;
        // Asked for, a category is drawn as before: only its templates, at their match cost.
        const std::vector<TemplateMatch> asked = lib.best(parts, 3, "other");
        ASSERT_EQ(asked.size(), 1u);
        EXPECT_NEAR(asked[0].cost, 0.0, 1e-9);
        EXPECT_EQ(lib.best(parts, 3, "chair").size(), 2u);
    }
}

TEST(TemplateLibrary, RequestOnlyOptionsRoundTripAndAreChecked) {
    RetrievalOptions o;
    o.request_only = {"other", "door"};
    const RetrievalOptions back = retrieval_options_from_json(to_json(o));
    EXPECT_EQ(back.request_only, o.request_only);
    // Older libraries lack the key: every category competes.
    EXPECT_TRUE(retrieval_options_from_json(nlohmann::json::object()).request_only.empty());
    // The cost of a request-only template without a category: absent means never (infinite).
    EXPECT_FALSE(to_json(o).contains("request_only_cost"));
    EXPECT_TRUE(std::isinf(back.request_only_cost));
    o.request_only_cost = 0.3;
    EXPECT_EQ(to_json(o)["request_only_cost"], 0.3);
    EXPECT_EQ(retrieval_options_from_json(to_json(o)).request_only_cost, 0.3);
    for (const char* bad : {R"({"request_only_cost": -0.1})", R"({"request_only_cost": "0.3"})"}) {
        try {
            retrieval_options_from_json(nlohmann::json::parse(bad));
            ADD_FAILURE() << "accepted " << bad;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::format) << e.what();
            EXPECT_NE(std::string(e.what()).find("request_only_cost"), std::string::npos)
                << e.what();
        }
    }
    for (const char* bad : {R"({"request_only": "other"})", R"({"request_only": [1]})",
                            R"({"request_only": [""]})"}) {
        try {
            retrieval_options_from_json(nlohmann::json::parse(bad));
            ADD_FAILURE() << "accepted " << bad;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::format) << e.what();
            EXPECT_NE(std::string(e.what()).find("request_only"), std::string::npos) << e.what();
        }
    }
}

TEST(TemplateLibrary, ExtraPairCostsSteerTheAssignment) {
    const std::vector<io::ShapeRecord> shapes = test::three_template_shapes();
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64);
    const std::vector<PartDescriptor> parts = describe_parts(shapes[0], 64);  // 4 parts
    const TemplateMatch plain = lib.match(parts, 0);
    EXPECT_NEAR(plain.cost, 0.0, 1e-9);
    // No extra costs: the same as match(); a price on the pairs 2-2 and 3-3 swaps them.
    EXPECT_EQ(lib.match(parts, 0, {}).assignment, plain.assignment);
    std::vector<double> extra(16, 0.0);
    extra[2 * 4 + 2] = extra[3 * 4 + 3] = 100.0;
    const TemplateMatch swapped = lib.match(parts, 0, extra);
    EXPECT_EQ(swapped.assignment[2], 3);
    EXPECT_EQ(swapped.assignment[3], 2);
    EXPECT_GT(swapped.cost, 0.0);
    // The wrong count is a usage error.
    try {
        lib.match(parts, 0, std::vector<double>(15, 0.0));
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::usage);
    }
}

TEST(TemplateLibrary, EqualCostsKeepLibraryOrder) {
    const io::ShapeRecord s = test::make_shape("x", 3, 32, 9);
    io::ShapeRecord twin = s;
    twin.shape_id = "y";
    const TemplateLibrary lib = TemplateLibrary::build({&s, &twin}, 32);
    const std::vector<TemplateMatch> best = lib.best(describe_parts(s, 32), 2);
    ASSERT_EQ(best.size(), 2u);
    EXPECT_EQ(best[0].template_index, 0u);
    EXPECT_EQ(best[1].template_index, 1u);
}

TEST(TemplateLibrary, PruningGivesWhatSolvingEveryAssignmentGives) {
    std::vector<io::ShapeRecord> shapes;
    for (unsigned i = 0; i < 40; ++i)
        shapes.push_back(test::make_shape("s" + std::to_string(i), 2 + int(i % 7), 32, 100 + i,
                                          i % 3 == 0));
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 32);
    for (unsigned q = 0; q < 6; ++q) {
        const io::ShapeRecord query = test::make_shape("q", 3 + int(q), 32, 500 + q);
        const std::vector<PartDescriptor> parts = describe_parts(query, 32);
        std::vector<TemplateMatch> all;
        for (std::size_t t = 0; t < lib.templates().size(); ++t) {
            all.push_back(lib.match(parts, t));
            EXPECT_LE(lib.lower_bound(parts, t), all.back().cost + 1e-9) << "template " << t;
        }
        std::stable_sort(all.begin(), all.end(), [](const TemplateMatch& a, const TemplateMatch& b) {
            return a.cost < b.cost;
        });
        for (std::size_t k : {1u, 3u, 10u}) {
            const std::vector<TemplateMatch> best = lib.best(parts, k);
            ASSERT_EQ(best.size(), k);
            for (std::size_t i = 0; i < k; ++i) {
                EXPECT_EQ(best[i].template_index, all[i].template_index) << "query " << q << " k " << k;
                EXPECT_DOUBLE_EQ(best[i].cost, all[i].cost);
                EXPECT_EQ(best[i].assignment, all[i].assignment);
            }
        }
    }
}

TEST(TemplateLibrary, LibraryRoundTripsThroughItsFiles) {
    test::TempDir dir;
    const std::vector<io::ShapeRecord> shapes = test::three_template_shapes();
    RetrievalOptions o;
    o.spread_weight = 1.5;
    o.unlike_cost = 0.5;
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64, o);
    const fs::path out = dir.path() / "lib";
    lib.save(out.string(), {{"note", "test"}});
    EXPECT_TRUE(TemplateLibrary::is_library(out.string()));
    EXPECT_TRUE(TemplateLibrary::is_library((out / "model.json").string()));
    EXPECT_FALSE(TemplateLibrary::is_library((dir.path() / "nowhere").string()));
    const TemplateLibrary back = TemplateLibrary::load(out.string());
    EXPECT_EQ(back.points(), 64);
    EXPECT_DOUBLE_EQ(back.options().spread_weight, 1.5);
    EXPECT_DOUBLE_EQ(back.options().unlike_cost, 0.5);
    ASSERT_EQ(back.templates().size(), 3u);
    for (std::size_t t = 0; t < 3; ++t) {
        EXPECT_EQ(back.templates()[t].id, lib.templates()[t].id);
        EXPECT_TRUE(back.templates()[t].poses.isApprox(lib.templates()[t].poses));
        EXPECT_TRUE(back.templates()[t].centre.isApprox(lib.templates()[t].centre));
        EXPECT_GT(back.templates()[t].centre.norm(), 1e-3f);  // the fixtures are off the origin
        for (std::size_t i = 0; i < lib.templates()[t].parts.size(); ++i) {
            EXPECT_TRUE(
                back.templates()[t].parts[i].extent.isApprox(lib.templates()[t].parts[i].extent));
            EXPECT_EQ(back.templates()[t].parts[i].class_size,
                      lib.templates()[t].parts[i].class_size);
        }
    }
    const nlohmann::json info = nlohmann::json::parse(io::read_file((out / "model.json").string()));
    EXPECT_EQ(info["format"], kTemplatesFormat);
    EXPECT_EQ(info["dataset"]["note"], "test");
}

void expect_format_error(const fs::path& lib, const std::string& needle) {
    try {
        TemplateLibrary::load(lib.string());
        ADD_FAILURE() << "loaded a broken library (" << needle << ")";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format) << e.what();
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

TEST(TemplateLibrary, BrokenLibrariesAreFormatErrorsNamingTheFile) {
    test::TempDir dir;
    const std::vector<io::ShapeRecord> shapes = test::three_template_shapes();
    const TemplateLibrary lib = TemplateLibrary::build(test::record_pointers(shapes), 64);
    const fs::path out = dir.path() / "lib";
    lib.save(out.string());
    const std::string json = io::read_file((out / "model.json").string());
    const std::string weights = io::read_file((out / "templates.safetensors").string());

    // A changed weights file: the checksum.
    std::string flipped = weights;
    flipped.back() ^= 0x01;
    io::write_file_atomic((out / "templates.safetensors").string(), flipped);
    expect_format_error(out, "SHA-256");

    // A library whose tensors hold fewer parts than its list says.
    nlohmann::json j = nlohmann::json::parse(json);
    j.erase("weights_sha256");
    j["templates"][0]["parts"] = 5;
    io::write_file_atomic((out / "templates.safetensors").string(), weights);
    io::write_file_atomic((out / "model.json").string(), j.dump());
    expect_format_error(out, "templates.safetensors: tensor 'descriptors' must be F32");

    // A template over the part limit.
    j = nlohmann::json::parse(json);
    j.erase("weights_sha256");
    j["templates"][0]["parts"] = 300;
    io::write_file_atomic((out / "model.json").string(), j.dump());
    expect_format_error(out, "300 parts (1 to 256)");

    // NaN in the poses.
    io::SafetensorsFile f = io::decode_safetensors(weights);
    for (io::NamedTensor& t : f.tensors)
        if (t.name == "poses") {
            const float nan = std::numeric_limits<float>::quiet_NaN();
            std::memcpy(t.bytes.data(), &nan, sizeof nan);
        }
    j = nlohmann::json::parse(json);
    j.erase("weights_sha256");
    io::write_file_atomic((out / "templates.safetensors").string(), io::encode_safetensors(f));
    io::write_file_atomic((out / "model.json").string(), j.dump());
    expect_format_error(out, "NaN");

    // Centres of the wrong shape; a library written before there were centres reads its
    // templates as centred on the origin.
    f = io::decode_safetensors(weights);
    for (io::NamedTensor& t : f.tensors)
        if (t.name == "centres") t.shape = {1, 9};
    io::write_file_atomic((out / "templates.safetensors").string(), io::encode_safetensors(f));
    expect_format_error(out, "tensor 'centres' must be F32 [3, 3]");
    // Offsets of the wrong shape, or out of range.
    f = io::decode_safetensors(weights);
    for (io::NamedTensor& t : f.tensors)
        if (t.name == "offsets") t.shape = {3, 12};
    io::write_file_atomic((out / "templates.safetensors").string(), io::encode_safetensors(f));
    expect_format_error(out, "tensor 'offsets' must be F32 [12, 3]");
    f = io::decode_safetensors(weights);
    for (io::NamedTensor& t : f.tensors)
        if (t.name == "offsets") {
            const float huge = 1e9f;
            std::memcpy(t.bytes.data(), &huge, sizeof huge);
        }
    io::write_file_atomic((out / "templates.safetensors").string(), io::encode_safetensors(f));
    expect_format_error(out, "offset of part 0 out of range");
    f = io::decode_safetensors(weights);
    f.tensors.erase(std::remove_if(f.tensors.begin(), f.tensors.end(),
                                   [](const io::NamedTensor& t) { return t.name == "centres"; }),
                    f.tensors.end());
    io::write_file_atomic((out / "templates.safetensors").string(), io::encode_safetensors(f));
    {
        const TemplateLibrary old = TemplateLibrary::load(out.string());
        ASSERT_EQ(old.templates().size(), 3u);
        for (const TemplateLibrary::Template& t : old.templates())
            EXPECT_TRUE(t.centre.isZero()) << t.id;
    }

    // Other format tags, versions and options (the weights as written).
    io::write_file_atomic((out / "templates.safetensors").string(), weights);
    j = nlohmann::json::parse(json);
    j["format_version"] = 2;
    io::write_file_atomic((out / "model.json").string(), j.dump());
    expect_format_error(out, "format_version 2");
    j = nlohmann::json::parse(json);
    j["options"]["spread_weight"] = -1;
    io::write_file_atomic((out / "model.json").string(), j.dump());
    expect_format_error(out, "spread_weight");
    j = nlohmann::json::parse(json);
    j["options"]["unlike_cost"] = "high";
    io::write_file_atomic((out / "model.json").string(), j.dump());
    expect_format_error(out, "unlike_cost");
    // A library written before unlike_cost existed reads with its default.
    j = nlohmann::json::parse(json);
    j["options"].erase("unlike_cost");
    io::write_file_atomic((out / "model.json").string(), j.dump());
    EXPECT_DOUBLE_EQ(TemplateLibrary::load(out.string()).options().unlike_cost,
                     RetrievalOptions{}.unlike_cost);
    j = nlohmann::json::parse(json);
    j["weights"] = "../elsewhere.safetensors";
    io::write_file_atomic((out / "model.json").string(), j.dump());
    expect_format_error(out, "must be a file next to it");
    j = nlohmann::json::parse(json);
    j["format"] = 5;  // a field of the wrong JSON type
    io::write_file_atomic((out / "model.json").string(), j.dump());
    expect_format_error(out, "model.json");
    io::write_file_atomic((out / "model.json").string(), "[1, 2]");
    expect_format_error(out, "not a JSON object");
    EXPECT_FALSE(TemplateLibrary::is_library(out.string()));
}

}  // namespace
}  // namespace partasm::model
