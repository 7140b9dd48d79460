// Export -> import -> compare round trips, byte-identical output, glTF validator.
#include "io/export.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/import.h"
#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

/// World-space position of every triangle corner, in triangle order: independent of how an
/// importer re-indexes vertices.
Eigen::MatrixX3d corner_positions(const io::Part& p) {
    const Eigen::MatrixX3d w = io::world_positions(p);
    Eigen::MatrixX3d c(3 * p.mesh.triangles.rows(), 3);
    for (Eigen::Index f = 0; f < p.mesh.triangles.rows(); ++f)
        for (int k = 0; k < 3; ++k) c.row(3 * f + k) = w.row(p.mesh.triangles(f, k));
    return c;
}

io::Scene rotated_chair() {
    io::Scene s = test::make_chair_scene();
    // Rotations on the nodes, so that the round trip checks transforms and not just vertices.
    s.parts[1].transform = test::make_transform({1, 2, 3}, 0.7, {0.2, 0.225, -0.2});
    s.parts[5].transform = test::make_transform({1, 0, 0}, -0.2, {0, 0.725, -0.21});
    return s;
}

class ExportRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(ExportRoundTrip, KeepsPartsNamesAndWorldPositions) {
    test::TempDir tmp;
    const io::Scene s = rotated_chair();
    const std::string path = (tmp / ("chair." + GetParam())).string();
    io::export_scene(s, path);
    const io::Scene r = io::import_scene(path);
    ASSERT_EQ(r.parts.size(), s.parts.size());
    const double extent = io::world_bounds(s).size().norm();
    for (std::size_t i = 0; i < s.parts.size(); ++i) {
        EXPECT_EQ(r.parts[i].name, s.parts[i].name);
        const Eigen::MatrixX3d a = corner_positions(s.parts[i]), b = corner_positions(r.parts[i]);
        ASSERT_EQ(a.rows(), b.rows()) << s.parts[i].name;
        const double err = (a - b).cwiseAbs().maxCoeff() / extent;
        EXPECT_LE(err, 1e-6) << s.parts[i].name;
    }
    ASSERT_EQ(r.materials.size() >= 2, true);
    EXPECT_EQ(r.materials[r.parts[4].material()].name, "fabric");
    EXPECT_NEAR(r.materials[r.parts[4].material()].base_color[2], 0.8f, 1e-6);
}

TEST_P(ExportRoundTrip, TwoExportsAreByteIdentical) {
    test::TempDir tmp;
    const io::Scene s = rotated_chair();
    const fs::path a = tmp / "a", b = tmp / "b";
    fs::create_directories(a);
    fs::create_directories(b);
    io::export_scene(s, (a / ("chair." + GetParam())).string());
    io::export_scene(s, (b / ("chair." + GetParam())).string());
    for (const auto& e : fs::directory_iterator(a)) {
        const fs::path other = b / e.path().filename();
        ASSERT_TRUE(fs::exists(other)) << other;
        EXPECT_EQ(test::read_text(e.path()), test::read_text(other)) << e.path().filename();
    }
}

INSTANTIATE_TEST_SUITE_P(Formats, ExportRoundTrip, ::testing::Values("glb", "gltf", "obj"));

TEST(Export, GltfKeepsLocalMeshAndTransformOnNode) {
    test::TempDir tmp;
    const io::Scene s = rotated_chair();
    const std::string path = (tmp / "chair.gltf").string();
    io::export_scene(s, path);
    const auto j = nlohmann::json::parse(test::read_text(path));
    ASSERT_EQ(j["nodes"].size(), 6u);
    EXPECT_EQ(j["nodes"][1]["name"], "leg_1");
    ASSERT_TRUE(j["nodes"][1].contains("matrix"));
    EXPECT_NEAR(j["nodes"][1]["matrix"][12].get<double>(), 0.2, 1e-12);  // column-major translation
    // The leg mesh is stored centred in its own frame: its max x is half the leg width.
    const int acc = j["meshes"][1]["primitives"][0]["attributes"]["POSITION"];
    EXPECT_NEAR(j["accessors"][acc]["max"][0].get<double>(), 0.02, 1e-6);
    EXPECT_EQ(j["nodes"][4]["extras"]["label"], "seat");
}

TEST(Export, UnknownExtensionIsUsageError) {
    const io::Scene s = test::make_chair_scene();
    try {
        io::export_scene(s, "/tmp/x.fbx");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::usage);
    }
}

TEST(Export, MissingFolderIsOutputErrorAndLeavesNothing) {
    test::TempDir tmp;
    const io::Scene s = test::make_chair_scene();
    try {
        io::export_scene(s, (tmp / "no" / "such" / "x.glb").string());
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::output);
    }
    EXPECT_TRUE(fs::is_empty(tmp.path()));
}

std::string validator_script() { return std::string(PARTASM_TOOLS_DIR) + "/validate-gltf.js"; }

TEST(Export, PassesKhronosValidator) {
    const fs::path module = fs::path(PARTASM_TOOLS_DIR) / "node_modules" / "gltf-validator";
    ASSERT_TRUE(fs::exists(module)) << "gltf-validator missing: run scripts/install-deps.sh";
    test::TempDir tmp;
    io::Scene s = rotated_chair();
    // A sheared transform must be baked so that node matrices stay TRS-decomposable.
    s.parts[0].transform(0, 1) = 0.3;
    io::export_scene(s, (tmp / "chair.glb").string());
    io::export_scene(s, (tmp / "chair.gltf").string());
    const auto r = test::run_shell("node " + test::shell_quote(validator_script()) + " " +
                                   test::shell_quote((tmp / "chair.glb").string()) + " " +
                                   test::shell_quote((tmp / "chair.gltf").string()));
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("\"errors\":0"), std::string::npos) << r.out;
    // And the baked part still lands where it was.
    const io::Scene back = io::import_scene((tmp / "chair.glb").string());
    const double err = (io::world_positions(back.parts[0]) - io::world_positions(s.parts[0]))
                           .cwiseAbs()
                           .maxCoeff();
    EXPECT_LE(err, 1e-6);
}

}  // namespace
}  // namespace partasm

namespace partasm {
namespace {

const std::string kRedPixelPng(
    "\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x01\x00\x00\x00"
    "\x01\x08\x02"
    "\x00\x00\x00\x90\x77\x53\xde\x00\x00\x00\x0c\x49\x44\x41\x54\x78\x9c\x63\xf8\xcf\xc0\x00\x00"
    "\x03\x01\x01"
    "\x00\xc9\xfe\x92\xef\x00\x00\x00\x00\x49\x45\x4e\x44\xae\x42\x60\x82",
    69);

TEST(Export, TexturesAreCarriedThroughFormats) {
    test::TempDir tmp;
    std::filesystem::create_directories(tmp / "src" / "tex");
    test::write_text(tmp / "src" / "tex" / "red.png", kRedPixelPng);
    io::Scene s = test::make_chair_scene();
    s.base_dir = (tmp / "src").string();
    s.materials[0].base_color_texture = "tex/red.png";
    // External texture -> embedded in GLB.
    io::export_scene(s, (tmp / "a.glb").string());
    const io::Scene a = io::import_scene((tmp / "a.glb").string());
    ASSERT_EQ(a.materials[a.parts[0].material()].base_color_image, kRedPixelPng);
    // Embedded (GLB) -> GLB again, and -> OBJ with the image written beside it.
    io::export_scene(a, (tmp / "b.glb").string());
    const io::Scene b = io::import_scene((tmp / "b.glb").string());
    EXPECT_EQ(b.materials[b.parts[0].material()].base_color_image, kRedPixelPng);
    io::export_scene(a, (tmp / "c.obj").string());
    const io::Scene c = io::import_scene((tmp / "c.obj").string());
    const std::string tex = c.materials[c.parts[0].material()].base_color_texture;
    ASSERT_FALSE(tex.empty());
    EXPECT_EQ(test::read_text(tmp / tex), kRedPixelPng);
    const auto r = test::run_shell(
        "node " + test::shell_quote(std::string(PARTASM_TOOLS_DIR) + "/validate-gltf.js") + " " +
        test::shell_quote((tmp / "b.glb").string()));
    EXPECT_EQ(r.exit_code, 0) << r.out;
}

}  // namespace
}  // namespace partasm
