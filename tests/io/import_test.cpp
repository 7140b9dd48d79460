// Import: part policies, folders of part files, instancing, units and up axis.
#include "io/import.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/export.h"
#include "tests/support/fixtures.h"
#include "tests/support/hostile_inputs.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

/// One node whose mesh holds two separate boxes in two materials (as the second material
/// range), plus a plain box node.
io::Scene two_material_scene() {
    io::Scene s;
    io::Material a, b;
    a.name = "red";
    b.name = "blue";
    s.materials = {a, b};
    io::Part p;
    p.name = "double";
    p.mesh = test::make_box({1, 1, 1});
    io::Part other;
    other.mesh = test::make_box({0.5f, 0.5f, 0.5f});
    p.set_material(0);
    other.set_material(1);
    io::append_part_mesh(p, other, test::make_transform({0, 1, 0}, 0, {3, 0, 0}));
    s.parts.push_back(p);
    io::Part single;
    single.name = "single";
    single.mesh = test::make_box({1, 2, 1});
    single.transform = test::make_transform({0, 1, 0}, 0, {0, 5, 0});
    single.set_material(0);
    s.parts.push_back(single);
    return s;
}

TEST(ImportScene, SplitPolicies) {
    test::TempDir tmp;
    const std::string path = (tmp / "two.glb").string();
    io::export_scene(two_material_scene(), path);
    io::ImportOptions o;
    o.split = io::SplitPolicy::node;
    EXPECT_EQ(io::import_scene(path, o).parts.size(), 2u);
    o.split = io::SplitPolicy::mesh;
    const io::Scene by_mesh = io::import_scene(path, o);
    EXPECT_EQ(by_mesh.parts.size(), 3u);
    o.split = io::SplitPolicy::components;
    const io::Scene comps = io::import_scene(path, o);
    ASSERT_EQ(comps.parts.size(), 3u);
    EXPECT_EQ(comps.parts[0].mesh.triangle_count(), 12u);
    EXPECT_EQ(comps.parts[1].mesh.triangle_count(), 12u);
    // Names stay unique.
    EXPECT_NE(comps.parts[0].name, comps.parts[1].name);
}

TEST(ImportScene, NodePolicyKeepsBothMaterialsOfOneNode) {
    test::TempDir tmp;
    const std::string path = (tmp / "two.glb").string();
    io::export_scene(two_material_scene(), path);
    const io::Scene s = io::import_scene(path);
    ASSERT_EQ(s.parts[0].materials.size(), 2u);
    EXPECT_EQ(s.materials[s.parts[0].materials[0].material].name, "red");
    EXPECT_EQ(s.materials[s.parts[0].materials[1].material].name, "blue");
}

TEST(ImportScene, FolderOfPartFilesGivesOnePartPerFile) {
    test::TempDir tmp;
    const io::Scene chair = test::make_chair_scene();
    fs::create_directories(tmp / "objs");
    for (std::size_t i = 0; i < chair.parts.size(); ++i) {
        io::Scene one;
        one.parts.push_back(chair.parts[i]);
        one.parts.back().name = "mesh";
        io::export_scene(one, (tmp / "objs" / ("original-" + std::to_string(i) + ".obj")).string());
    }
    const io::Scene s = io::import_scene((tmp / "objs").string());
    ASSERT_EQ(s.parts.size(), chair.parts.size());
    EXPECT_EQ(s.parts[0].name, "original-0");
    // Each file's geometry lands in world space (transform baked) with an identity part transform.
    EXPECT_TRUE(s.parts[4].transform.isIdentity());
    EXPECT_NEAR(io::world_bounds(s.parts[4]).center().y(), 0.475, 1e-6);
}

TEST(ImportScene, MeshInstancedByTwoNodesGivesTwoParts) {
    test::TempDir tmp;
    // One triangle as a data: URI buffer (3 x VEC3 float + 3 ushort indices), used by two nodes.
    const std::string gltf = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],
      "nodes":[{"name":"a","mesh":0},{"name":"b","mesh":0,"translation":[2,0,0]}],
      "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
      "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                   {"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}],
      "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],
      "buffers":[{"byteLength":42,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIA"}]})";
    test::write_text(tmp / "inst.gltf", gltf);
    const io::Scene s = io::import_scene((tmp / "inst.gltf").string());
    ASSERT_EQ(s.parts.size(), 2u);
    EXPECT_EQ(s.parts[0].name, "a");
    EXPECT_EQ(s.parts[1].name, "b");
    EXPECT_NEAR(io::world_bounds(s.parts[1]).min.x(), 2.0, 1e-9);
    EXPECT_EQ(s.unit_scale, 1.0);
    EXPECT_EQ(s.up_axis, io::UpAxis::y);
}

// A glTF's vertex arrays are kept as the file holds them (two triangles whose shared corners are
// stored twice: 6 vertices, not 4), and a material no mesh uses is left out (issue 20, item 10:
// `info` reports what the file holds and what the model uses).
TEST(ImportScene, GltfKeepsTheFilesVerticesAndDropsUnusedMaterials) {
    test::TempDir tmp;
    const std::string gltf = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
      "nodes":[{"name":"quad","mesh":0}],
      "materials":[{"name":"never_used"},{"name":"paint"}],
      "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"material":1}]}],
      "accessors":[{"bufferView":0,"componentType":5126,"count":6,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                   {"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}],
      "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":72},{"buffer":0,"byteOffset":72,"byteLength":12}],
      "buffers":[{"byteLength":84,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAACAPwAAAAAAAAAAAACAPwAAgD8AAAAAAAAAAAAAgD8AAAAAAAABAAIAAwAEAAUA"}]})";
    test::write_text(tmp / "quad.gltf", gltf);
    const io::Scene s = io::import_scene((tmp / "quad.gltf").string());
    ASSERT_EQ(s.parts.size(), 1u);
    EXPECT_EQ(s.vertex_count(), 6u);
    EXPECT_EQ(s.triangle_count(), 2u);
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].name, "paint");
    EXPECT_EQ(s.parts[0].material(), 0);
    // OBJ indexes positions, normals and coordinates separately per face corner: there the
    // distinct corners are the vertices (identical ones merged), 4 here.
    io::export_scene(s, (tmp / "quad.obj").string());
    const io::Scene o = io::import_scene((tmp / "quad.obj").string());
    EXPECT_EQ(o.vertex_count(), 4u);
    EXPECT_EQ(o.triangle_count(), 2u);
}

TEST(ImportScene, DuplicateNodeNamesAreMadeUnique) {
    test::TempDir tmp;
    io::Scene s = test::make_chair_scene();
    for (auto& p : s.parts) p.name = "part";
    io::export_scene(s, (tmp / "dup.glb").string());
    const io::Scene r = io::import_scene((tmp / "dup.glb").string());
    ASSERT_EQ(r.parts.size(), 6u);
    EXPECT_EQ(r.parts[0].name, "part");
    EXPECT_EQ(r.parts[1].name, "part_1");
    EXPECT_EQ(r.parts[5].name, "part_5");
}

TEST(ImportScene, MaterialPolicyMergesEachMaterialAcrossNodes) {
    test::TempDir tmp;
    const std::string path = (tmp / "two.glb").string();
    io::export_scene(two_material_scene(), path);
    io::ImportOptions o;
    o.split = io::SplitPolicy::material;
    const io::Scene s = io::import_scene(path, o);
    // "red": the first box of the double node and the single node; "blue": the second box.
    ASSERT_EQ(s.parts.size(), 2u);
    EXPECT_EQ(s.parts[0].name, "red");
    EXPECT_EQ(s.parts[1].name, "blue");
    EXPECT_EQ(s.parts[0].mesh.triangle_count(), 24u);
    EXPECT_EQ(s.parts[1].mesh.triangle_count(), 12u);
    EXPECT_EQ(s.parts[0].material(), 0);
    EXPECT_EQ(s.parts[1].material(), 1);
    // The geometry stays where it was: same world bounds as the node split.
    o.split = io::SplitPolicy::node;
    const io::Scene by_node = io::import_scene(path, o);
    EXPECT_TRUE(io::world_bounds(s).min.isApprox(io::world_bounds(by_node).min, 1e-5));
    EXPECT_TRUE(io::world_bounds(s).max.isApprox(io::world_bounds(by_node).max, 1e-5));
    std::size_t tris = 0;
    for (const io::Part& p : s.parts) tris += p.mesh.triangle_count();
    EXPECT_EQ(tris, by_node.triangle_count());
}

TEST(ImportScene, ParsesSplitPolicyNames) {
    EXPECT_EQ(io::parse_split_policy("components"), io::SplitPolicy::components);
    EXPECT_EQ(io::parse_split_policy("material"), io::SplitPolicy::material);
    EXPECT_STREQ(io::to_string(io::SplitPolicy::material), "material");
    EXPECT_THROW(io::parse_split_policy("faces"), Error);
}

TEST(ImportScene, ImportableExtensions) {
    for (const char* e : {"glb", ".gltf", "OBJ", "fbx", "ply", "stl", "dae", "3mf"})
        EXPECT_TRUE(io::is_importable_extension(e)) << e;
    for (const char* e : {"mtl", "bin", "png", "", "docx"})
        EXPECT_FALSE(io::is_importable_extension(e)) << e;
}

}  // namespace
}  // namespace partasm

namespace partasm {
namespace {

TEST(ImportScene, ReadsAsciiPly) {
    test::TempDir tmp;
    test::write_text(
        tmp / "t.ply",
        "ply\nformat ascii 1.0\ncomment one triangle\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
        "vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    const io::Scene s = io::import_scene((tmp / "t.ply").string());
    ASSERT_EQ(s.parts.size(), 1u);
    EXPECT_EQ(s.triangle_count(), 1u);
}

TEST(ImportScene, RefusesPlyWithTooFewElements) {
    test::TempDir tmp;
    test::write_text(
        tmp / "t.ply",
        "ply\nformat ascii 1.0\nelement vertex 300\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0 0 0\n");
    EXPECT_THROW(io::import_scene((tmp / "t.ply").string()), Error);
}

}  // namespace
}  // namespace partasm

namespace partasm {
namespace {

namespace fs = std::filesystem;

using test::write_nested_gltf;

TEST(ImportScene, DeepNodeHierarchyIsReadWithoutRecursion) {
    test::TempDir tmp;
    const io::Scene s = io::import_scene(write_nested_gltf(tmp.path(), 1000).string());
    ASSERT_EQ(s.parts.size(), 1u);
    EXPECT_EQ(s.parts[0].name, "n0");
}

TEST(ImportScene, NodeHierarchyPastTheDepthLimitIsAFormatError) {
    // 5000 levels crashed every command with a stack overflow when nodes were visited recursively.
    test::TempDir tmp;
    const fs::path file = write_nested_gltf(tmp.path(), 5000);
    try {
        io::import_scene(file.string());
        FAIL() << "a 5000-level hierarchy was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
        EXPECT_NE(std::string(e.what()).find("node hierarchy deeper than 1024 levels"),
                  std::string::npos)
            << e.what();
        EXPECT_EQ(std::string(e.what()).rfind(file.string(), 0), 0u)
            << "names the file: " << e.what();
    }
}

TEST(ImportScene, NamesAreValidUtf8WithoutControlCharacters) {
    // An OBJ group name with an invalid byte and an ANSI escape sequence: convert and assemble
    // used to fail on it (invalid UTF-8 in JSON), info printed the escape to the terminal.
    test::TempDir tmp;
    test::write_text(tmp / "bad.obj",
                     "o chair\xff\x1b[31mred\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
                     "o leg\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 4 5 6\n");
    const io::Scene s = io::import_scene((tmp / "bad.obj").string());
    ASSERT_EQ(s.parts.size(), 2u);
    EXPECT_EQ(s.parts[0].name, "chair\xEF\xBF\xBD_[31mred");
    EXPECT_EQ(s.parts[1].name, "leg");
    io::export_scene(s, (tmp / "bad.glb").string());  // names go into glTF JSON
    EXPECT_EQ(io::import_scene((tmp / "bad.glb").string()).parts[0].name, s.parts[0].name);
}

}  // namespace
}  // namespace partasm

namespace partasm {
namespace {

TEST(ImportScene, LineLoopPrimitivesAreRefusedBeforeAssimpSeesThem) {
    // assimp 5.2's glTF reader can dereference a null face on a LINE_LOOP primitive (gltf_fuzz,
    // tests/fuzz/regressions/gltf_fuzz): the file is refused with a format error instead.
    test::TempDir tmp;
    const std::string file = (tmp / "chair.gltf").string();
    io::export_scene(test::make_chair_scene(), file);
    auto j = nlohmann::json::parse(test::read_text(file));
    j["meshes"][1]["primitives"][0]["mode"] = 2;
    test::write_text(file, j.dump());
    try {
        io::import_scene(file);
        FAIL() << "a LINE_LOOP primitive was handed to assimp";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
        EXPECT_NE(std::string(e.what()).find(file + ": mesh 1: LINE_LOOP primitives are refused"),
                  std::string::npos)
            << e.what();
    }
    j["meshes"][1]["primitives"][0]["mode"] = 9;
    test::write_text(file, j.dump());
    EXPECT_THROW(io::import_scene(file), Error);
}

}  // namespace
}  // namespace partasm
