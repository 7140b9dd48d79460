// Model and report comparison: names, transforms, geometry hashes, tolerances.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/export.h"
#include "io/import.h"
#include "pipeline/report/scene_diff.h"
#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

TEST(SceneDiff, IdenticalModelsAreWithinTolerance) {
    const io::Scene a = test::make_chair_scene();
    const pipeline::SceneDiff d = pipeline::diff_scenes(a, a);
    EXPECT_TRUE(d.within_tolerance);
    EXPECT_EQ(d.parts.size(), 6u);
    EXPECT_TRUE(d.only_in_a.empty());
    EXPECT_EQ(d.max_transform_diff, 0.0);
    EXPECT_EQ(d.parts[0].hash_a, d.parts[0].hash_b);
}

TEST(SceneDiff, MovedPartIsOutsideAndNamed) {
    const io::Scene a = test::make_chair_scene();
    io::Scene b = a;
    b.parts[4].transform(1, 3) += 1e-3;
    auto d = pipeline::diff_scenes(a, b);
    EXPECT_FALSE(d.within_tolerance);
    EXPECT_FALSE(d.parts[4].within_tolerance);
    EXPECT_TRUE(d.parts[3].within_tolerance);
    EXPECT_NEAR(d.parts[4].transform_diff, 1e-3, 1e-12);
    EXPECT_NEAR(d.parts[4].vertex_distance, 1e-3, 1e-9);
    EXPECT_NE(pipeline::scene_diff_text(d, {}).find("part 'seat'"), std::string::npos);
    pipeline::SceneDiffOptions loose;
    loose.tolerance = 2e-3;
    EXPECT_TRUE(pipeline::diff_scenes(a, b, loose).within_tolerance);
}

TEST(SceneDiff, GeometryHashSeesChangedVertices) {
    const io::Scene a = test::make_chair_scene();
    io::Scene b = a;
    b.parts[0].mesh.positions(0, 0) += 1e-2f;
    const auto d = pipeline::diff_scenes(a, b);
    EXPECT_NE(d.parts[0].hash_a, d.parts[0].hash_b);
    EXPECT_FALSE(d.within_tolerance);
    EXPECT_EQ(pipeline::geometry_hash(a.parts[0].mesh),
              pipeline::geometry_hash(a.parts[1].mesh));  // same leg
    // Baking the transform into the vertices (as OBJ does) is still the same model.
    io::Scene baked = a;
    for (io::Part& p : baked.parts) {
        const Eigen::MatrixX3d w = io::world_positions(p);
        p.mesh.positions = w.cast<float>();
        p.transform.setIdentity();
    }
    const auto db = pipeline::diff_scenes(a, baked);
    EXPECT_TRUE(db.within_tolerance) << pipeline::scene_diff_text(db, {});
    EXPECT_GT(db.max_transform_diff, 0.1);
}

TEST(SceneDiff, MissingRenamedAndReorderedParts) {
    const io::Scene a = test::make_chair_scene();
    io::Scene b = a;
    b.parts[5].name = "backrest";
    auto d = pipeline::diff_scenes(a, b);
    EXPECT_FALSE(d.within_tolerance);
    EXPECT_EQ(d.only_in_a, std::vector<std::string>{"back"});
    EXPECT_EQ(d.only_in_b, std::vector<std::string>{"backrest"});
    io::Scene c = a;
    std::swap(c.parts[0], c.parts[1]);
    d = pipeline::diff_scenes(a, c);
    EXPECT_TRUE(d.within_tolerance);
    EXPECT_FALSE(d.same_order);
}

TEST(SceneDiff, GlbRoundTripIsWithinTolerance) {
    test::TempDir dir;
    const io::Scene a = test::make_chair_scene();
    io::export_scene(a, (dir / "a.glb").string());
    io::export_scene(a, (dir / "a.obj").string());
    const io::Scene glb = io::import_scene((dir / "a.glb").string());
    EXPECT_TRUE(pipeline::diff_scenes(a, glb).within_tolerance);
    // OBJ bakes transforms and the importer may re-index vertices: the names still match.
    const io::Scene obj = io::import_scene((dir / "a.obj").string());
    const auto d = pipeline::diff_scenes(glb, obj);
    EXPECT_TRUE(d.only_in_a.empty() && d.only_in_b.empty()) << pipeline::scene_diff_text(d, {});
}

TEST(SceneDiff, ReportsCompareMatricesAndClassesButNotTimings) {
    io::AssemblyReport a;
    a.model = "m";
    a.parts = {{"leg", test::make_transform({0, 1, 0}, 0.3, {1, 0, 0}), 0},
               {"seat", Eigen::Matrix4d::Identity(), 1}};
    a.timings_ms = {{"import", 1.0}};
    io::AssemblyReport b = a;
    b.timings_ms = {{"import", 99.0}};
    EXPECT_TRUE(pipeline::diff_assembly_reports(a, b).within_tolerance);
    b.parts[1].class_id = 0;
    EXPECT_FALSE(pipeline::diff_assembly_reports(a, b).within_tolerance);
    b = a;
    b.parts[0].matrix(0, 3) += 1e-4;
    auto d = pipeline::diff_assembly_reports(a, b);
    EXPECT_FALSE(d.within_tolerance);
    const auto j = nlohmann::json::parse(pipeline::scene_diff_json(d, {}));
    EXPECT_EQ(j["within_tolerance"], false);
    EXPECT_EQ(j["parts"][0]["name"], "leg");
    EXPECT_NEAR(j["parts"][0]["transform_diff"].get<double>(), 1e-4, 1e-12);
}

}  // namespace
}  // namespace partasm
