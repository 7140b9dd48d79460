// io/gltf_indices.h: triangles with out-of-range indices counted per primitive mode, and what
// import_scene does with them (a warning, or Error(format) under ImportOptions::strict).
#include "io/gltf_indices.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/error.h"
#include "io/import.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

using nlohmann::json;

// A glTF document with one buffer: 4 float3 vertices, then the u16 indices; one primitive of
// `mode` over them.
struct Doc {
    json doc;
    std::string bin;
};

Doc make_doc(const std::vector<std::uint16_t>& idx, int mode) {
    Doc d;
    const float pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    d.bin.assign(reinterpret_cast<const char*>(pos), sizeof pos);
    d.bin.append(reinterpret_cast<const char*>(idx.data()), idx.size() * 2);
    while (d.bin.size() % 4) d.bin.push_back('\0');
    d.doc = {
        {"asset", {{"version", "2.0"}}},
        {"buffers", {{{"byteLength", d.bin.size()}}}},
        {"bufferViews",
         {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
          {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", idx.size() * 2}}}},
        {"accessors",
         {{{"bufferView", 0},
           {"componentType", 5126},
           {"count", 4},
           {"type", "VEC3"},
           {"min", {0, 0, 0}},
           {"max", {1, 1, 0}}},
          {{"bufferView", 1}, {"componentType", 5123}, {"count", idx.size()}, {"type", "SCALAR"}}}},
        {"meshes",
         {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"mode", mode}}}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"scenes", {{{"nodes", {0}}}}},
        {"scene", 0}};
    return d;
}

std::uint64_t count(const Doc& d) {
    return io::count_out_of_range_triangles(d.doc,
                                            [&](std::size_t) { return std::string_view(d.bin); });
}

TEST(GltfIndices, CountsTrianglesWithAnIndexPastTheVertexCount) {
    EXPECT_EQ(count(make_doc({0, 1, 2, 1, 3, 2}, 4)), 0u);
    EXPECT_EQ(count(make_doc({0, 1, 2, 1, 4, 2, 9, 9, 9}, 4)), 2u);
    // Strip 0 1 2 7 3: triangles (0 1 2) (1 2 7) (2 7 3); fan 0 1 7 3: (0 1 7) (0 7 3).
    EXPECT_EQ(count(make_doc({0, 1, 2, 7, 3}, 5)), 2u);
    EXPECT_EQ(count(make_doc({0, 1, 7, 3}, 6)), 2u);
    EXPECT_EQ(count(make_doc({0, 1, 9}, 1)), 0u);  // lines lose no triangle
    // Each mesh once, however many nodes use it.
    Doc twice = make_doc({0, 1, 9}, 4);
    twice.doc["nodes"].push_back({{"mesh", 0}});
    EXPECT_EQ(count(twice), 1u);
}

std::string base64(const std::string& in) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < in.size(); i += 3) {
        const std::uint32_t n = (std::uint8_t(in[i]) << 16) |
                                (i + 1 < in.size() ? std::uint8_t(in[i + 1]) << 8 : 0) |
                                (i + 2 < in.size() ? std::uint8_t(in[i + 2]) : 0);
        out += k[(n >> 18) & 63];
        out += k[(n >> 12) & 63];
        out += i + 1 < in.size() ? k[(n >> 6) & 63] : '=';
        out += i + 2 < in.size() ? k[n & 63] : '=';
    }
    return out;
}

TEST(GltfIndices, ImportWarnsOrUnderStrictRefusesForEveryBufferSource) {
    test::TempDir dir;
    const Doc d = make_doc({0, 1, 2, 1, 3, 2, 0, 1, 40}, 4);  // the third triangle is lost
    // External .bin, data: URI, and GLB.
    Doc ext = d, uri = d;
    ext.doc["buffers"][0]["uri"] = "mesh.bin";
    test::write_text(dir / "mesh.bin", d.bin);
    test::write_text(dir / "ext.gltf", ext.doc.dump());
    uri.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(d.bin);
    test::write_text(dir / "uri.gltf", uri.doc.dump());
    std::string js = d.doc.dump();
    while (js.size() % 4) js.push_back(' ');
    std::string glb = "glTF";
    const auto u32 = [&](std::uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
    u32(2);
    u32(std::uint32_t(12 + 8 + js.size() + 8 + d.bin.size()));
    u32(std::uint32_t(js.size()));
    u32(0x4E4F534Au);
    glb += js;
    u32(std::uint32_t(d.bin.size()));
    u32(0x004E4942u);
    glb += d.bin;
    test::write_text(dir / "bin.glb", glb);
    for (const char* name : {"ext.gltf", "uri.gltf", "bin.glb"}) {
        const std::string file = (dir / name).string();
        const io::Scene s = io::import_scene(file);
        EXPECT_EQ(s.triangle_count(), 2u) << name;
        io::ImportOptions strict;
        strict.strict = true;
        try {
            io::import_scene(file, strict);
            ADD_FAILURE() << name << ": accepted under strict";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::format) << e.what();
            EXPECT_NE(std::string(e.what()).find(file + ": 1 triangle with vertex indices past"),
                      std::string::npos)
                << e.what();
        }
    }
    // As a user sees it: a warning at the default verbosity; --strict: exit 2, one line.
    const std::string in = test::shell_quote((dir / "ext.gltf").string());
    const std::string out = (dir / "out.glb").string();
    auto r = test::run_partasm("convert " + in + " " + test::shell_quote(out));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("1 triangle with vertex indices past the vertex count dropped"),
              std::string::npos)
        << r.err;
    std::filesystem::remove(out);
    r = test::run_partasm("convert --strict " + in + " " + test::shell_quote(out));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.rfind("partasm: error: " + (dir / "ext.gltf").string() + ": 1 triangle", 0),
              0u)
        << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace partasm
