// Export -> import -> compare round trips, byte-identical output, glTF validator.
#include "io/export.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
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

namespace partasm {
namespace {

// A centimetre, Z-up chair: the scene an FBX in cm gives.
io::Scene centimetre_z_up_chair() {
    io::Scene s = rotated_chair();
    for (io::Part& p : s.parts) p.transform.topRightCorner<3, 1>() *= 100.0;
    for (io::Part& p : s.parts) p.mesh.positions *= 100.0f;
    s.unit_scale = 0.01;
    s.up_axis = io::UpAxis::z;
    return s;
}

TEST(ExportUnits, GltfIsInMetresYUpAndReadsBackInFileUnits) {
    test::TempDir tmp;
    const io::Scene s = centimetre_z_up_chair();
    const std::string path = (tmp / "chair.gltf").string();
    io::export_scene(s, path);
    const auto j = nlohmann::json::parse(test::read_text(path));
    // One root node that scales by 0.01 and turns +Z up onto +Y; the parts below it.
    ASSERT_EQ(j["scenes"][0]["nodes"].size(), 1u);
    const nlohmann::json& root = j["nodes"][j["scenes"][0]["nodes"][0].get<int>()];
    EXPECT_EQ(root["name"], io::kUnitNodeName);
    EXPECT_EQ(root["children"].size(), s.parts.size());
    Eigen::Matrix4d m;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m(r, c) = root["matrix"][4 * c + r].get<double>();
    // A point 90 cm up (+Z) is 0.9 m up (+Y) in the glTF.
    const Eigen::Vector4d up = m * Eigen::Vector4d(0, 0, 90, 1);
    EXPECT_NEAR(up.y(), 0.9, 1e-12);
    EXPECT_NEAR(up.x(), 0.0, 1e-12);
    EXPECT_NEAR(up.z(), 0.0, 1e-12);
    // Every vertex: glTF height (+Y, metres) = source height (+Z, centimetres) / 100.
    for (const io::Part& p : s.parts)
        for (Eigen::Index v = 0; v < p.mesh.positions.rows(); ++v) {
            const Eigen::Vector4d x =
                p.transform * Eigen::Vector4d(p.mesh.positions(v, 0), p.mesh.positions(v, 1),
                                              p.mesh.positions(v, 2), 1);
            EXPECT_NEAR((m * x).y(), 0.01 * x.z(), 1e-9);
        }
    // Read back: the same parts in centimetres, Z up, as partasm wrote them.
    for (const char* ext : {".gltf", ".glb"}) {
        const std::string file = (tmp / (std::string("chair") + ext)).string();
        io::export_scene(s, file);
        const io::Scene back = io::import_scene(file);
        EXPECT_DOUBLE_EQ(back.unit_scale, 0.01) << ext;
        EXPECT_EQ(back.up_axis, io::UpAxis::z) << ext;
        ASSERT_EQ(back.parts.size(), s.parts.size()) << ext;
        for (std::size_t i = 0; i < s.parts.size(); ++i)
            EXPECT_LE((back.parts[i].transform - s.parts[i].transform).cwiseAbs().maxCoeff(), 1e-5)
                << ext << " " << s.parts[i].name;
    }
    // The Khronos validator accepts the root node (its matrix is TRS: a uniform scale and a turn).
    const auto v = test::run_shell("node " + test::shell_quote(validator_script()) + " " +
                                   test::shell_quote((tmp / "chair.glb").string()));
    EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
    EXPECT_NE(v.out.find("\"errors\":0"), std::string::npos) << v.out;
    // A scene in metres, Y up, gets no root node.
    io::export_scene(rotated_chair(), (tmp / "m.gltf").string());
    const auto jm = nlohmann::json::parse(test::read_text(tmp / "m.gltf"));
    EXPECT_EQ(jm["scenes"][0]["nodes"].size(), jm["nodes"].size());
}

TEST(ExportUnits, ObjStatesItsUnitAndAttribution) {
    test::TempDir tmp;
    io::Scene s = centimetre_z_up_chair();
    s.copyright = "Jane Doe, CC-BY-4.0";
    io::export_scene(s, (tmp / "chair.obj").string());
    const std::string obj = test::read_text(tmp / "chair.obj");
    EXPECT_NE(obj.find("# units: 1 unit = 0.01 m, up axis +Z\n"), std::string::npos)
        << obj.substr(0, 200);
    EXPECT_NE(obj.find("# copyright: Jane Doe, CC-BY-4.0\n"), std::string::npos);
}

TEST(ExportAttribution, EveryCommandThatWritesAModelKeepsTheSourcesAttribution) {
    // A Sketchfab-style glTF: author, licence, source and title in asset.extras, no copyright.
    test::TempDir tmp;
    const std::string src = (tmp / "src.gltf").string();
    io::export_scene(rotated_chair(), src);
    auto j = nlohmann::json::parse(test::read_text(src));
    j["asset"]["extras"] = {{"author", "Jane Doe (https://example.org/jane)"},
                            {"license", "CC-BY-4.0 (http://creativecommons.org/licenses/by/4.0/)"},
                            {"source", "https://example.org/chair"},
                            {"title", "Chair"}};
    test::write_text(src, j.dump());
    const io::Scene in = io::import_scene(src);
    EXPECT_EQ(in.copyright,
              "Jane Doe (https://example.org/jane), CC-BY-4.0 "
              "(http://creativecommons.org/licenses/by/4.0/)");
    const std::string q = test::shell_quote(src);
    const auto out = [&](const char* name) { return (tmp / name).string(); };
    const std::vector<std::pair<std::string, std::string>> commands = {
        {"convert " + q + " " + test::shell_quote(out("c.glb")), out("c.glb")},
        {"scramble " + q + " -o " + test::shell_quote(out("s.glb")), out("s.glb")},
        {"normalize " + q + " -o " + test::shell_quote(out("n.gltf")), out("n.gltf")}};
    for (const auto& [command, file] : commands) {
        const auto r = test::run_partasm(command);
        ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.err;
        const io::Scene back = io::import_scene(file);
        EXPECT_EQ(back.copyright, in.copyright) << command;
        std::map<std::string, std::string> meta(back.metadata.begin(), back.metadata.end());
        EXPECT_EQ(meta["title"], "Chair") << command;
        EXPECT_EQ(meta["source"], "https://example.org/chair") << command;
    }
}

}  // namespace
}  // namespace partasm

namespace partasm {
namespace {

TEST(ExportMaterials, OnlyUsedMaterialsAreWrittenAndPartsKeepTheirs) {
    io::Scene s = rotated_chair();
    s.materials.clear();
    for (const char* name : {"unused_default", "oak", "steel"}) {
        io::Material m;
        m.name = name;
        s.materials.push_back(m);
    }
    for (std::size_t i = 0; i < s.parts.size(); ++i) s.parts[i].set_material(i % 2 ? 2 : 1);
    test::TempDir tmp;
    io::export_scene(s, (tmp / "chair.gltf").string());
    const auto j = nlohmann::json::parse(test::read_text(tmp / "chair.gltf"));
    ASSERT_EQ(j["materials"].size(), 2u);
    EXPECT_EQ(j["materials"][0]["name"], "oak");
    EXPECT_EQ(j["materials"][1]["name"], "steel");
    const io::Scene back = io::import_scene((tmp / "chair.gltf").string());
    for (std::size_t i = 0; i < s.parts.size(); ++i)
        EXPECT_EQ(back.materials[std::size_t(back.parts[i].material())].name,
                  i % 2 ? "steel" : "oak")
            << s.parts[i].name;
}

// Texture coordinates are written only for parts whose material has a texture: without one
// they are an unused accessor (glTF validator UNUSED_OBJECT).
TEST(ExportMaterials, TexCoordsOnlyWhereATextureUsesThem) {
    const std::string png(
        "\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x01\x00"
        "\x00\x00\x01\x08\x02\x00\x00\x00\x90\x77\x53\xde\x00\x00\x00\x0c\x49\x44\x41\x54\x78"
        "\x9c\x63\xf8\xcf\xc0\x00\x00\x03\x01\x01\x00\xc9\xfe\x92\xef\x00\x00\x00\x00\x49\x45"
        "\x4e\x44\xae\x42\x60\x82",
        69);
    io::Scene s = rotated_chair();
    s.materials.assign(2, io::Material{});
    s.materials[1].base_color_image = png;
    for (std::size_t i = 0; i < s.parts.size(); ++i) {
        io::Mesh& m = s.parts[i].mesh;
        m.uvs = io::MatrixX2f::Constant(m.positions.rows(), 2, 0.5f);
        s.parts[i].set_material(i == 0 ? 1 : 0);  // only part 0 is textured
    }
    test::TempDir tmp;
    io::export_scene(s, (tmp / "chair.gltf").string());
    const auto j = nlohmann::json::parse(test::read_text(tmp / "chair.gltf"));
    ASSERT_EQ(j["meshes"].size(), s.parts.size());
    for (std::size_t i = 0; i < s.parts.size(); ++i)
        EXPECT_EQ(j["meshes"][i]["primitives"][0]["attributes"].contains("TEXCOORD_0"), i == 0)
            << s.parts[i].name;
    const auto r = test::run_shell(
        "node " + test::shell_quote(std::string(PARTASM_TOOLS_DIR) + "/validate-gltf.js") + " " +
        test::shell_quote((tmp / "chair.gltf").string()));
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_EQ(r.out.find("UNUSED_OBJECT"), std::string::npos) << r.out;
    // The textured part keeps its coordinates through a round trip.
    const io::Scene back = io::import_scene((tmp / "chair.gltf").string());
    EXPECT_EQ(back.parts[0].mesh.uvs.rows(), s.parts[0].mesh.uvs.rows());
    EXPECT_EQ(back.parts[1].mesh.uvs.rows(), 0);
}

// OBJ the same way: the .mtl names only the materials parts use, `vt` lines and `f v/vt/vn`
// only for the textured part.
TEST(ExportMaterials, ObjWritesOnlyUsedMaterialsAndTexCoordsWhereATextureUsesThem) {
    io::Scene s = rotated_chair();
    s.materials.assign(3, io::Material{});
    s.materials[0].name = "unused_default";
    s.materials[1].name = "painted";
    s.materials[2].name = "textured";
    s.materials[2].base_color_image = std::string("\xff\xd8\xff\xe0", 4) + std::string(16, 'j');
    for (std::size_t i = 0; i < s.parts.size(); ++i) {
        io::Mesh& m = s.parts[i].mesh;
        m.uvs = io::MatrixX2f::Constant(m.positions.rows(), 2, 0.5f);
        s.parts[i].set_material(i == 0 ? 2 : 1);
    }
    test::TempDir tmp;
    io::export_scene(s, (tmp / "chair.obj").string());
    const std::string mtl = test::read_text(tmp / "chair.mtl");
    EXPECT_EQ(mtl.find("unused_default"), std::string::npos) << mtl;
    EXPECT_NE(mtl.find("newmtl painted"), std::string::npos) << mtl;
    EXPECT_NE(mtl.find("newmtl textured"), std::string::npos) << mtl;
    const std::string obj = test::read_text(tmp / "chair.obj");
    std::size_t vt = 0, pos = 0;
    while ((pos = obj.find("\nvt ", pos)) != std::string::npos) ++vt, ++pos;
    EXPECT_EQ(vt, std::size_t(s.parts[0].mesh.positions.rows()));
    const io::Scene back = io::import_scene((tmp / "chair.obj").string());
    ASSERT_EQ(back.parts.size(), s.parts.size());
    EXPECT_EQ(back.materials.size(), 2u);
    for (std::size_t i = 0; i < back.parts.size(); ++i)
        EXPECT_EQ(back.materials[std::size_t(back.parts[i].material())].name,
                  i == 0 ? "textured" : "painted")
            << s.parts[i].name;
}

}  // namespace
}  // namespace partasm
