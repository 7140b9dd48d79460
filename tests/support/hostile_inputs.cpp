// tests/support/hostile_inputs.h: the hostile scene files and model folders, written from code.
#include "tests/support/hostile_inputs.h"

#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>

#include "io/export.h"
#include "tests/support/fixtures.h"
#include "tests/support/sh3f_fixture.h"
#include "tests/support/test_support.h"

namespace partasm::test {

namespace fs = std::filesystem;

fs::path write_nested_gltf(const fs::path& dir, int depth) {
    const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    write_text(dir / "tri.bin", std::string(reinterpret_cast<const char*>(tri), sizeof tri));
    std::string nodes;
    for (int k = 0; k < depth; ++k) {
        if (k) nodes += ",";
        nodes += "{\"name\":\"n" + std::to_string(k) + "\"";
        if (k == 0) nodes += ",\"mesh\":0";
        if (k + 1 < depth) nodes += ",\"children\":[" + std::to_string(k + 1) + "]";
        nodes += "}";
    }
    const std::string gltf =
        R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[)" + nodes +
        R"(],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
        R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],)"
        R"("bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"uri":"tri.bin","byteLength":36}]})";
    const fs::path path = dir / ("nested" + std::to_string(depth) + ".gltf");
    write_text(path, gltf);
    return path;
}

namespace {

// An OBJ of two unit boxes named `a` and `b` side by side (then whatever `extra` appends).
std::string two_box_obj(const std::string& a, const std::string& b, const std::string& extra) {
    return obj_box(a, "", 0, 0, 0, 1, 1, 1, 1) + obj_box(b, "", 2, 0, 0, 3, 1, 1, 9) + extra;
}

}  // namespace

std::vector<HostileFile> write_hostile_scenes(const fs::path& dir) {
    fs::create_directories(dir);
    std::vector<HostileFile> out;
    const auto add = [&](const std::string& name, const std::string& file, const std::string& bytes,
                         bool readable) {
        write_text(dir / file, bytes);
        out.push_back({name, dir / file, readable});
    };
    out.push_back({"5000-level node hierarchy", write_nested_gltf(dir, 5000), false});
    std::string garbage;
    for (int i = 0; i < 512; ++i) garbage += static_cast<char>(0x80 + (i * 37) % 128);
    add("random non-UTF-8 bytes", "garbage.gltf", garbage, false);
    add("names with invalid UTF-8 and terminal escapes", "names.obj",
        two_box_obj("seat\xff\xfe", "leg\x1b[31m_partasm: error: forged", ""), true);
    add("a zero-area part", "flat.obj",
        two_box_obj("a", "b", "o flat\nv 0 0 0\nv 1 1 1\nv 2 2 2\nf 17 18 19\n"), true);
    add("non-finite coordinates", "nan.obj", two_box_obj("a", "b", "v nan 0 0\n"), false);
    {
        // One triangle in range, one past the vertex count, in a data: URI buffer.
        const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
        const std::uint16_t idx[6] = {0, 1, 2, 0, 1, 7};
        std::string bin(reinterpret_cast<const char*>(pos), sizeof pos);
        bin.append(reinterpret_cast<const char*>(idx), sizeof idx);
        nlohmann::json doc = {
            {"asset", {{"version", "2.0"}}},
            {"buffers", {{{"byteLength", bin.size()}, {"uri", "bad_index.bin"}}}},
            {"bufferViews",
             {{{"buffer", 0}, {"byteLength", 36}},
              {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 12}}}},
            {"accessors",
             {{{"bufferView", 0},
               {"componentType", 5126},
               {"count", 3},
               {"type", "VEC3"},
               {"min", {0, 0, 0}},
               {"max", {1, 1, 0}}},
              {{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
            {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
            {"nodes", {{{"mesh", 0}, {"name", "tri"}}}},
            {"scenes", {{{"nodes", {0}}}}},
            {"scene", 0}};
        write_text(dir / "bad_index.bin", bin);
        add("indices past the vertex count", "bad_index.gltf", doc.dump(), true);
    }
    {
        io::export_scene(make_chair_scene(), (dir / "whole.glb").string());
        const std::string glb = read_text(dir / "whole.glb");
        fs::remove(dir / "whole.glb");
        add("a GLB cut in half", "half.glb", glb.substr(0, glb.size() / 2), false);
    }
    add("a glTF field of the wrong JSON type", "typed.gltf",
        R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"data:,AAAA"}],)"
        R"("bufferViews":[{"buffer":[0],"byteLength":4}]})",
        false);
    add("a buffer outside the folder", "escape.gltf",
        R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"../../etc/passwd"}]})",
        false);
    return out;
}

std::vector<HostileFile> write_hostile_models(const fs::path& model, const fs::path& dir) {
    std::vector<HostileFile> out;
    const nlohmann::json info = nlohmann::json::parse(read_text(model / "model.json"));
    const std::string weights = read_text(model / "model.safetensors");
    const auto add = [&](const std::string& name, const nlohmann::json& j, const std::string& w) {
        const fs::path d = dir / ("model_" + std::to_string(out.size()));
        fs::create_directories(d);
        write_text(d / "model.json", j.is_string() ? j.get<std::string>() : j.dump(1));
        write_text(d / "model.safetensors", w);
        out.push_back({name, d, false});
    };
    std::string flipped = weights;
    flipped[flipped.size() / 2] ^= 0x5a;
    add("a weights file that does not match its SHA-256", info, flipped);
    nlohmann::json no_sha = info;
    no_sha.erase("weights_sha256");
    add("truncated weights", no_sha, weights.substr(0, weights.size() / 3));
    std::string huge = weights;
    const std::uint64_t len = 1ull << 60;
    std::memcpy(huge.data(), &len, 8);
    add("a header length of 2^60", no_sha, huge);
    nlohmann::json big = info;
    big["architecture"]["points"] = 1000000000;
    add("architecture.points of 10^9", big, weights);
    nlohmann::json typed = info;
    typed["format_version"] = "1";
    add("format_version as a string", typed, weights);
    nlohmann::json away = info;
    away["weights"] = "../../etc/passwd";
    add("weights outside the folder", away, weights);
    add("model.json that is not JSON", nlohmann::json("{\"format\": \"partasm-model\""), weights);
    return out;
}

}  // namespace partasm::test
