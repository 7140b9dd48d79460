// Import through assimp. assimp is only ever handed a file after partasm's own checks
// (existence, non-empty, GLB container, glTF/OBJ references); its post-processing is limited to
// steps that work per mesh (triangulation, vertex welding, normals), never the ones that merge
// meshes or flatten the node graph (PreTransformVertices, OptimizeMeshes, OptimizeGraph).
#include "io/import.h"

#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/MemoryIOWrapper.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <openssl/evp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <Eigen/LU>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <set>
#include <string_view>
#include <unordered_map>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/gltf_indices.h"
#include "io/text.h"
#include "io/import_memory.h"
#include "io/sh3f_library.h"
#include "io/uri_policy.h"

namespace partasm::io {

namespace fs = std::filesystem;
using nlohmann::json;

SplitPolicy parse_split_policy(const std::string& text) {
    if (text == "node") return SplitPolicy::node;
    if (text == "mesh") return SplitPolicy::mesh;
    if (text == "components") return SplitPolicy::components;
    if (text == "material") return SplitPolicy::material;
    throw Error(ErrorKind::usage, "unknown split policy '" + text + "' (node, mesh or components)");
}

const char* to_string(SplitPolicy policy) {
    switch (policy) {
        case SplitPolicy::node: return "node";
        case SplitPolicy::mesh: return "mesh";
        case SplitPolicy::components: return "components";
        case SplitPolicy::material: return "material";
    }
    return "node";
}

namespace {

std::string lower_extension(const fs::path& p) {
    std::string ext = p.extension().string();
    if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

// Files that travel beside models but are not models themselves.
const std::set<std::string> kNotModels = {"mtl",  "bin",  "png", "jpg", "jpeg", "json", "txt", "md",
                                          "ktx2", "webp", "tga", "bmp", "dds",  "hdr",  "exr"};

// ---- pre-checks: what assimp is never handed ---------------------------------------------------

std::uint32_t read_u32(const std::string& s, std::size_t off) {
    std::uint32_t v;
    std::memcpy(&v, s.data() + off, 4);
    return v;  // GLB is little-endian, as is every platform partasm builds on
}

// What import takes from a glTF document besides what assimp reads: the triangles assimp will
// drop, and the source's attribution (asset.copyright, asset.extras) that every command writing a
// model keeps (io/export.cpp).
struct GltfFacts {
    std::uint64_t dropped_triangles = 0;
    std::string copyright;
    std::vector<std::pair<std::string, std::string>> metadata;
};

// asset.copyright and the string (or number) members of asset.extras, as Scene::copyright and
// Scene::metadata; without a copyright, one is made from extras' author and licence (as
// Sketchfab's exports carry them). partasm's own unit_scale/up_axis extras are not attribution.
void read_gltf_attribution(const json& doc, GltfFacts& facts) {
    const auto asset = doc.find("asset");
    if (asset == doc.end() || !asset->is_object()) return;
    if (const auto c = asset->find("copyright"); c != asset->end() && c->is_string())
        facts.copyright = sanitize_name(c->get<std::string>());
    const auto extras = asset->find("extras");
    if (extras == asset->end() || !extras->is_object()) return;
    std::string author, license;
    for (const auto& [key, value] : extras->items()) {
        if (key == "unit_scale" || key == "up_axis") continue;
        std::string text;
        if (value.is_string())
            text = value.get<std::string>();
        else if (value.is_number() || value.is_boolean())
            text = value.dump();
        else
            continue;
        text = sanitize_name(text);
        if (key == "author") author = text;
        if (key == "license" || key == "licence") license = text;
        facts.metadata.emplace_back(sanitize_name(key), text);
    }
    if (facts.copyright.empty() && !author.empty())
        facts.copyright = license.empty() ? author : author + ", " + license;
}

// The bytes of a data: URI ("data:<type>;base64,<payload>"); nothing for another encoding.
std::string decode_data_uri(const std::string& uri) {
    const auto comma = uri.find(',');
    if (comma == std::string::npos || uri.rfind(";base64", comma) == std::string::npos) return {};
    std::string payload = uri.substr(comma + 1);
    payload.erase(std::remove_if(payload.begin(), payload.end(),
                                 [](unsigned char c) { return std::isspace(c); }),
                  payload.end());
    if (payload.size() % 4 != 0) return {};
    std::string out(payload.size() / 4 * 3, '\0');
    const int n = EVP_DecodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                  reinterpret_cast<const unsigned char*>(payload.data()),
                                  static_cast<int>(payload.size()));
    if (n < 0) return {};
    std::size_t len = std::size_t(n);
    for (std::size_t k = payload.size(); k > 0 && payload[k - 1] == '=' && len > 0; --k) --len;
    out.resize(len);
    return out;
}

// Triangles whose indices point past their vertex count (io/gltf_indices.h), the buffers read
// from the GLB's BIN chunk, data: URIs or the files beside the glTF (already checked for size).
std::uint64_t count_dropped_triangles(const std::string& file, const json& doc,
                                      std::string_view glb_bin) {
    std::vector<std::optional<std::string>> cache;
    const json* buffers = doc.contains("buffers") ? &doc["buffers"] : nullptr;
    const auto buffer = [&](std::size_t b) -> std::string_view {
        if (!buffers || b >= buffers->size()) return {};
        cache.resize(buffers->size());
        const json& buf = (*buffers)[b];
        if (!buf.contains("uri")) return glb_bin;
        if (!cache[b]) {
            const std::string uri = buf["uri"].get<std::string>();
            cache[b] = is_data_uri(uri) ? decode_data_uri(uri)
                                        : read_file(resolve_reference(file, uri, "buffer"));
        }
        return *cache[b];
    };
    return count_out_of_range_triangles(doc, buffer);  // json errors: check_gltf_document
}

// Primitive modes: partasm reads triangles (points and lines are dropped), and assimp 5.2's
// glTF reader dereferences a null face on some LINE_LOOP primitives (found by gltf_fuzz;
// tests/fuzz/regressions/gltf_fuzz): a file with one is refused rather than handed to it.
template <class UintField>
void check_gltf_primitives(const std::string& file, const json& doc, const UintField& uint_field) {
    auto fail = [&](const std::string& what) {
        return Error(ErrorKind::format, file + ": " + what);
    };
    if (auto it = doc.find("meshes"); it != doc.end()) {
        if (!it->is_array()) throw fail("meshes is not an array");
        for (std::size_t m = 0; m < it->size(); ++m) {
            const json& mesh = (*it)[m];
            if (!mesh.is_object() || !mesh.contains("primitives")) continue;
            if (!mesh["primitives"].is_array())
                throw fail("mesh " + std::to_string(m) + ": primitives is not an array");
            for (const json& prim : mesh["primitives"]) {
                if (!prim.is_object()) throw fail("mesh " + std::to_string(m) + ": bad primitive");
                const auto mode = uint_field(prim, "mode", 4);
                if (mode > 6)
                    throw fail("mesh " + std::to_string(m) + ": unknown primitive mode " +
                               std::to_string(mode));
                if (mode == 2)
                    throw fail("mesh " + std::to_string(m) +
                               ": LINE_LOOP primitives are refused (the glTF reader, assimp "
                               "5.2, can crash on them; partasm reads only triangles)");
            }
        }
    }
}

/// Checks buffers, views and accessors for bounds, and that every uri stays inside the folder.
GltfFacts check_gltf_fields(const std::string& file, const json& doc, std::string_view glb_bin,
                            bool is_glb) {
    const std::uint64_t glb_bin_size = glb_bin.size();
    auto fail = [&](const std::string& what) {
        return Error(ErrorKind::format, file + ": " + what);
    };
    // An index, count, offset or enum field: absent gives `absent`; anything but a non-negative
    // integer (a string, 1.5, 4e68) is refused (nlohmann would convert a float with undefined
    // behaviour: gltf_fuzz).
    const auto uint_field = [&](const json& obj, const char* key, std::uint64_t absent) {
        const auto it = obj.find(key);
        if (it == obj.end()) return absent;
        if (it->is_number_unsigned()) return it->get<std::uint64_t>();
        if (it->is_number_integer() && it->get<std::int64_t>() >= 0)
            return static_cast<std::uint64_t>(it->get<std::int64_t>());
        throw fail(std::string("'") + key + "' is not a non-negative integer");
    };
    if (!doc.is_object()) throw fail("glTF JSON is not an object");
    auto asset = doc.find("asset");
    if (asset == doc.end() || !asset->is_object() || !asset->contains("version"))
        throw fail("not glTF: missing asset.version");
    if (!(*asset)["version"].is_string() ||
        (*asset)["version"].get<std::string>().rfind("2", 0) != 0)
        throw fail("unsupported glTF version (only 2.x)");

    std::vector<std::uint64_t> buffer_sizes;
    if (auto it = doc.find("buffers"); it != doc.end()) {
        if (!it->is_array()) throw fail("buffers is not an array");
        for (std::size_t b = 0; b < it->size(); ++b) {
            const json& buf = (*it)[b];
            if (!buf.is_object() || !buf.contains("byteLength") ||
                !buf["byteLength"].is_number_unsigned())
                throw fail("buffer " + std::to_string(b) + " has no valid byteLength");
            const std::uint64_t len = buf["byteLength"].get<std::uint64_t>();
            buffer_sizes.push_back(len);
            if (!buf.contains("uri")) {
                if (!is_glb || b != 0) throw fail("buffer " + std::to_string(b) + " has no uri");
                if (len > glb_bin_size)
                    throw fail("truncated GLB: buffer 0 needs " + std::to_string(len) +
                               " bytes, the BIN chunk has " + std::to_string(glb_bin_size));
                continue;
            }
            if (!buf["uri"].is_string()) throw fail("buffer uri is not a string");
            const std::string uri = buf["uri"].get<std::string>();
            if (is_data_uri(uri)) continue;
            const std::string path = resolve_reference(file, uri, "buffer");
            std::error_code ec;
            const auto size = fs::file_size(path, ec);
            if (ec) throw Error(ErrorKind::input, file + ": buffer '" + uri + "' cannot be read");
            if (size < len)
                throw fail("buffer '" + uri + "' is truncated: " + std::to_string(size) + " of " +
                           std::to_string(len) + " bytes");
        }
    }
    std::vector<std::uint64_t> view_sizes;
    if (auto it = doc.find("bufferViews"); it != doc.end()) {
        if (!it->is_array()) throw fail("bufferViews is not an array");
        for (std::size_t v = 0; v < it->size(); ++v) {
            const json& view = (*it)[v];
            const auto b = uint_field(view, "buffer", ~0ull);
            const auto off = uint_field(view, "byteOffset", 0);
            const auto len = uint_field(view, "byteLength", 0);
            if (b >= buffer_sizes.size())
                throw fail("bufferView " + std::to_string(v) + " names no buffer");
            if (off > buffer_sizes[b] || len > buffer_sizes[b] - off)
                throw fail("bufferView " + std::to_string(v) + " runs past the end of its buffer");
            view_sizes.push_back(len);
        }
    }
    if (auto it = doc.find("accessors"); it != doc.end()) {
        if (!it->is_array()) throw fail("accessors is not an array");
        static const std::map<std::string, int> kComponents = {
            {"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
            {"MAT2", 4},   {"MAT3", 9}, {"MAT4", 16}};
        for (std::size_t a = 0; a < it->size(); ++a) {
            const json& acc = (*it)[a];
            if (acc.contains("sparse")) throw fail("sparse accessors are not supported");
            (void)uint_field(acc, "count", 0);          // read by the index count too
            if (!acc.contains("bufferView")) continue;  // all zeros by spec
            const auto v = uint_field(acc, "bufferView", ~0ull);
            if (v >= view_sizes.size())
                throw fail("accessor " + std::to_string(a) + " names no bufferView");
            const auto count = uint_field(acc, "count", 0);
            const auto ctype = uint_field(acc, "componentType", 0);
            const int csize = (ctype == 5120 || ctype == 5121)   ? 1
                              : (ctype == 5122 || ctype == 5123) ? 2
                                                                 : 4;
            const auto comps = kComponents.find(acc.value("type", std::string()));
            if (comps == kComponents.end())
                throw fail("accessor " + std::to_string(a) + " has an unknown type");
            const std::uint64_t elem = static_cast<std::uint64_t>(csize) * comps->second;
            std::uint64_t stride = elem;
            const json& view = doc["bufferViews"][v];
            if (view.contains("byteStride"))
                stride = std::max<std::uint64_t>(elem, uint_field(view, "byteStride", elem));
            const auto off = uint_field(acc, "byteOffset", 0);
            if (count == 0) continue;
            if (count > (1ull << 40) || off + (count - 1) * stride + elem > view_sizes[v])
                throw fail("accessor " + std::to_string(a) +
                           " runs past the end of its bufferView");
        }
    }
    check_gltf_primitives(file, doc, uint_field);
    if (auto it = doc.find("images"); it != doc.end() && it->is_array()) {
        for (const json& img : *it) {
            if (!img.is_object() || !img.contains("uri")) continue;
            if (!img["uri"].is_string()) throw fail("image uri is not a string");
            const std::string uri = img["uri"].get<std::string>();
            if (!is_data_uri(uri)) resolve_reference(file, uri, "image");
        }
    }
    GltfFacts facts;
    facts.dropped_triangles = count_dropped_triangles(file, doc, glb_bin);
    read_gltf_attribution(doc, facts);
    return facts;
}

// check_gltf_fields, with a field of the wrong JSON type ("buffer": [], "count": "3") refused as
// the file's format error instead of escaping as a library exception (found by gltf_fuzz).
GltfFacts check_gltf_document(const std::string& file, const json& doc, std::string_view glb_bin,
                              bool is_glb) {
    try {
        return check_gltf_fields(file, doc, glb_bin, is_glb);
    } catch (const json::exception& e) {
        throw Error(ErrorKind::format, file + ": malformed glTF: " + e.what());
    }
}

GltfFacts check_glb(const std::string& file, const std::string& bytes) {
    auto fail = [&](const std::string& what) {
        return Error(ErrorKind::format, file + ": " + what);
    };
    if (bytes.size() < 12) throw fail("truncated GLB: " + std::to_string(bytes.size()) + " bytes");
    if (bytes.compare(0, 4, "glTF") != 0) throw fail("not a GLB file (bad magic)");
    if (read_u32(bytes, 4) != 2)
        throw fail("unsupported GLB version " + std::to_string(read_u32(bytes, 4)));
    const std::uint64_t length = read_u32(bytes, 8);
    if (length > bytes.size())
        throw fail("truncated GLB: header says " + std::to_string(length) + " bytes, file has " +
                   std::to_string(bytes.size()));
    if (length < 20) throw fail("truncated GLB: no JSON chunk");
    const std::uint64_t json_len = read_u32(bytes, 12);
    if (read_u32(bytes, 16) != 0x4E4F534Au) throw fail("GLB first chunk is not JSON");
    if (20 + json_len > length) throw fail("truncated GLB: JSON chunk runs past the end");
    std::uint64_t bin_size = 0;
    const std::uint64_t bin_at = 20 + json_len;
    if (bin_at + 8 <= length) {
        const std::uint64_t len = read_u32(bytes, bin_at);
        if (read_u32(bytes, bin_at + 4) == 0x004E4942u) {
            if (bin_at + 8 + len > length) throw fail("truncated GLB: BIN chunk runs past the end");
            bin_size = len;
        }
    }
    json doc;
    try {
        doc = json::parse(bytes.begin() + 20,
                          bytes.begin() + 20 + static_cast<std::ptrdiff_t>(json_len));
    } catch (const json::exception& e) {
        throw fail(std::string("GLB JSON chunk is not valid JSON: ") + e.what());
    }
    const std::string_view bin =
        bin_size > 0 ? std::string_view(bytes).substr(bin_at + 8, bin_size) : std::string_view();
    return check_gltf_document(file, doc, bin, true);
}

GltfFacts check_gltf(const std::string& file, const std::string& bytes) {
    json doc;
    try {
        doc = json::parse(bytes);
    } catch (const json::exception& e) {
        throw Error(ErrorKind::format, file + ": not valid glTF JSON: " + e.what());
    }
    return check_gltf_document(file, doc, {}, false);
}

bool token_is_non_finite(std::string_view tok) {
    std::string t;
    for (char c : tok) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.erase(0, 1);
    return t.rfind("nan", 0) == 0 || t.rfind("inf", 0) == 0;
}

/// OBJ: refuse material libraries outside the folder, and NaN/Inf coordinates (assimp's number
/// parser would read them as finite garbage).
void check_obj(const std::string& file, const std::string& bytes,
               const std::function<void(const std::string&)>& check_library) {
    std::size_t pos = 0, line_no = 0;
    while (pos < bytes.size()) {
        std::size_t end = bytes.find('\n', pos);
        if (end == std::string::npos) end = bytes.size();
        std::string_view line(bytes.data() + pos, end - pos);
        ++line_no;
        pos = end + 1;
        while (!line.empty() && (line.front() == ' ' || line.front() == '\t'))
            line.remove_prefix(1);
        if (line.size() < 2) continue;
        if (line[0] == 'v' && (line[1] == ' ' || line[1] == '\t' ||
                               ((line[1] == 'n' || line[1] == 't') && line.size() > 2 &&
                                (line[2] == ' ' || line[2] == '\t')))) {
            std::size_t i = 0;
            while (i < line.size()) {
                while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r'))
                    ++i;
                std::size_t j = i;
                while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
                if (j > i && token_is_non_finite(line.substr(i, j - i)))
                    throw Error(ErrorKind::format, file + ":" + std::to_string(line_no) +
                                                       ": non-finite coordinate '" +
                                                       std::string(line.substr(i, j - i)) + "'");
                i = j;
            }
        } else if (line.rfind("mtllib", 0) == 0 && line.size() > 6 &&
                   (line[6] == ' ' || line[6] == '\t')) {
            std::string name(line.substr(7));
            while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back())))
                name.pop_back();
            while (!name.empty() && std::isspace(static_cast<unsigned char>(name.front())))
                name.erase(0, 1);
            if (!name.empty()) check_library(name);
        }
    }
}

/// PLY: assimp's parser can loop forever on a malformed header, so the header is checked here:
/// magic, format, element declarations, end_header, and enough data for the declared counts.
void check_ply(const std::string& file, const std::string& bytes) {
    auto fail = [&](const std::string& what) {
        return Error(ErrorKind::format, file + ": " + what);
    };
    if (bytes.compare(0, 3, "ply") != 0 || bytes.size() < 4 ||
        (bytes[3] != '\n' && bytes[3] != '\r'))
        throw fail("not a PLY file (bad magic)");
    const std::size_t end = bytes.find("end_header", 0);
    if (end == std::string::npos || end > (1u << 20)) throw fail("PLY header has no end_header");
    std::size_t body = bytes.find('\n', end);
    body = body == std::string::npos ? bytes.size() : body + 1;
    std::string format;
    std::uint64_t min_bytes = 0, min_lines = 0;
    std::size_t pos = 3;
    std::uint64_t current_count = 0;
    bool binary = false;
    while (pos < end) {
        std::size_t nl = bytes.find('\n', pos);
        if (nl == std::string::npos || nl > end) nl = end;
        std::string line = bytes.substr(pos, nl - pos);
        pos = nl + 1;
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
        if (line.empty() || line.rfind("comment", 0) == 0 || line.rfind("obj_info", 0) == 0)
            continue;
        for (unsigned char c : line)
            if (c < 0x20 && c != '\t') throw fail("PLY header is not text");
        if (line.rfind("format ", 0) == 0) {
            format = line.substr(7);
            binary = format.rfind("binary_", 0) == 0;
            if (format.rfind("ascii", 0) != 0 && !binary)
                throw fail("unknown PLY format '" + format + "'");
        } else if (line.rfind("element ", 0) == 0) {
            const auto sp = line.rfind(' ');
            char* stop = nullptr;
            const std::string count = line.substr(sp + 1);
            current_count = std::strtoull(count.c_str(), &stop, 10);
            if (count.empty() || *stop != '\0')
                throw fail("PLY element count '" + count + "' is not a number");
            min_lines += current_count;
        } else if (line.rfind("property ", 0) == 0) {
            // A list property takes at least its count byte; a scalar at least one byte.
            min_bytes += current_count;
        } else {
            throw fail("unexpected PLY header line '" + line.substr(0, 40) + "'");
        }
    }
    if (format.empty()) throw fail("PLY header has no format line");
    const std::uint64_t have = bytes.size() - body;
    if (binary && have < min_bytes)
        throw fail("truncated PLY: body too short for the declared elements");
    if (!binary) {
        const auto lines = static_cast<std::uint64_t>(
            std::count(bytes.begin() + static_cast<std::ptrdiff_t>(body), bytes.end(), '\n'));
        if (lines + 1 < min_lines) throw fail("truncated PLY: fewer lines than declared elements");
    }
}

// ---- assimp scene -> partasm scene -------------------------------------------------------------

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
    Eigen::Matrix4d r;
    r << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
        m.d4;
    return r;
}

/// `in_memory`: the model is an archive member in folder `base_dir` of the archive, and its
/// textures are read through it as embedded images; else they are files beside the model.
/// Joins an archive folder and a reference ("a/b" + "c.png" -> "a/b/c.png").
std::string join_member(const std::string& folder, const std::string& reference) {
    std::string r = reference;
    std::replace(r.begin(), r.end(), '\\', '/');
    while (r.rfind("./", 0) == 0) r.erase(0, 2);
    return folder.empty() ? r : folder + "/" + r;
}

/// A texture of a model in memory: read from the archive and embedded, or dropped with a warning
/// (refused path, missing member, not PNG/JPEG), as a missing texture file is dropped on disk.
void read_member_texture(const ReadMember& read, const std::string& file, const std::string& folder,
                         std::string reference, Material& out) {
    // Some .mtl files end map_Kd lines with blanks, which assimp keeps.
    while (!reference.empty() && std::isspace(static_cast<unsigned char>(reference.back())))
        reference.pop_back();
    if (!is_safe_member_reference(reference)) {
        spdlog::warn("{}: texture '{}' leaves the archive folder; dropped", file, reference);
        return;
    }
    try {
        std::string bytes = read(join_member(folder, reference));
        const bool png =
            bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0;
        const bool jpeg = bytes.size() >= 3 && std::memcmp(bytes.data(), "\xff\xd8\xff", 3) == 0;
        if (png || jpeg)
            out.base_color_image = std::move(bytes);
        else
            spdlog::debug("{}: texture '{}' is neither PNG nor JPEG; dropped", file, reference);
    } catch (const Error& e) {
        // As on disk: a missing texture is dropped quietly (-v shows it).
        spdlog::debug("{} (texture dropped)", e.what());
    }
}

Material convert_material(const aiScene* ai, const aiMaterial* m, const std::string& file,
                          const std::string& base_dir, const ReadMember* in_memory = nullptr) {
    Material out;
    aiString name;
    if (m->Get(AI_MATKEY_NAME, name) == aiReturn_SUCCESS) out.name = sanitize_name(name.C_Str());
    aiColor4D c;
    if (m->Get(AI_MATKEY_BASE_COLOR, c) == aiReturn_SUCCESS ||
        m->Get(AI_MATKEY_COLOR_DIFFUSE, c) == aiReturn_SUCCESS)
        out.base_color = Eigen::Vector4f(c.r, c.g, c.b, c.a);
    float opacity = 1.0f;
    if (m->Get(AI_MATKEY_OPACITY, opacity) == aiReturn_SUCCESS && opacity < 1.0f && opacity >= 0.0f)
        out.base_color[3] = std::min(out.base_color[3], opacity);
    float f;
    if (m->Get(AI_MATKEY_METALLIC_FACTOR, f) == aiReturn_SUCCESS) out.metallic = f;
    if (m->Get(AI_MATKEY_ROUGHNESS_FACTOR, f) == aiReturn_SUCCESS) out.roughness = f;
    int two_sided = 0;
    if (m->Get(AI_MATKEY_TWOSIDED, two_sided) == aiReturn_SUCCESS)
        out.double_sided = two_sided != 0;
    for (aiTextureType t : {aiTextureType_BASE_COLOR, aiTextureType_DIFFUSE}) {
        aiString path;
        if (m->GetTexture(t, 0, &path) != aiReturn_SUCCESS) continue;
        std::string p = path.C_Str();
        if (p.empty()) break;
        if (const aiTexture* tex = ai->GetEmbeddedTexture(p.c_str())) {
            // Compressed embedded images (mHeight == 0) are carried as their encoded bytes.
            if (tex->mHeight == 0 && tex->pcData && tex->mWidth > 0)
                out.base_color_image.assign(reinterpret_cast<const char*>(tex->pcData),
                                            tex->mWidth);
            break;
        }
        if (p[0] == '*' || is_data_uri(p)) break;
        if (in_memory) {
            read_member_texture(*in_memory, file, base_dir, p, out);
            break;
        }
        try {
            const std::string full = resolve_reference(file, p, "texture");
            if (fs::exists(full))
                out.base_color_texture =
                    fs::path(full).lexically_relative(base_dir).generic_string();
            else
                spdlog::debug("{}: texture '{}' not found, dropped", file, p);
        } catch (const Error& e) {
            // Textures of OBJ/FBX files are not opened on import; one outside the folder is
            // dropped (never opened later either) rather than failing the whole model.
            spdlog::warn("{}", e.what());
        }
        break;
    }
    return out;
}

// Deepest node hierarchy read (docs/cli.md "Limits"); real scenes nest a few dozen levels.
constexpr std::size_t kMaxNodeDepth = 1024;

// The node assimp's glTF reader puts above a scene with several root nodes.
constexpr std::string_view kAssimpRootName = "ROOT";

struct Converter {
    const aiScene* ai;
    const ImportOptions& options;
    std::string file;
    Scene& scene;
    std::set<std::string> used_names;

    std::string unique_name(std::string base) {
        if (base.empty()) base = "part";
        std::string name = base;
        for (int k = 1; used_names.count(name); ++k) name = base + "_" + std::to_string(k);
        used_names.insert(name);
        return name;
    }

    void append_mesh(Part& part, const aiMesh* m) {
        Mesh& mesh = part.mesh;
        const auto v0 = mesh.positions.rows();
        const auto f0 = mesh.triangles.rows();
        const bool had_normals = v0 == 0 || mesh.normals.rows() == v0;
        const bool had_uvs = v0 == 0 || mesh.uvs.rows() == v0;
        std::size_t tris = 0;
        for (unsigned f = 0; f < m->mNumFaces; ++f) tris += m->mFaces[f].mNumIndices == 3;
        mesh.positions.conservativeResize(v0 + m->mNumVertices, 3);
        for (unsigned v = 0; v < m->mNumVertices; ++v)
            mesh.positions.row(v0 + v) << m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z;
        if (had_normals && m->mNormals) {
            mesh.normals.conservativeResize(v0 + m->mNumVertices, 3);
            for (unsigned v = 0; v < m->mNumVertices; ++v)
                mesh.normals.row(v0 + v) << m->mNormals[v].x, m->mNormals[v].y, m->mNormals[v].z;
        } else {
            mesh.normals.resize(0, 3);
        }
        if (had_uvs && m->mTextureCoords[0]) {
            mesh.uvs.conservativeResize(v0 + m->mNumVertices, 2);
            for (unsigned v = 0; v < m->mNumVertices; ++v)
                mesh.uvs.row(v0 + v) << m->mTextureCoords[0][v].x, m->mTextureCoords[0][v].y;
        } else {
            mesh.uvs.resize(0, 2);
        }
        mesh.triangles.conservativeResize(f0 + static_cast<Eigen::Index>(tris), 3);
        Eigen::Index t = f0;
        for (unsigned f = 0; f < m->mNumFaces; ++f) {
            const aiFace& face = m->mFaces[f];
            if (face.mNumIndices != 3) continue;
            for (int k = 0; k < 3; ++k)
                mesh.triangles(t, k) = static_cast<std::uint32_t>(v0) + face.mIndices[k];
            ++t;
        }
        if (tris > 0) {
            const int mat =
                static_cast<int>(m->mMaterialIndex) < static_cast<int>(scene.materials.size())
                    ? static_cast<int>(m->mMaterialIndex)
                    : -1;
            MaterialRange r{static_cast<std::uint32_t>(f0), static_cast<std::uint32_t>(tris), mat};
            if (!part.materials.empty() && part.materials.back().material == mat)
                part.materials.back().triangle_count += r.triangle_count;
            else
                part.materials.push_back(r);
        }
    }

    void check_limit(const std::string& name, std::size_t tris) const {
        if (tris > options.max_triangles_per_part)
            throw Error(ErrorKind::input, file + ": part '" + name + "' has " +
                                              std::to_string(tris) +
                                              " triangles, over the limit of " +
                                              std::to_string(options.max_triangles_per_part));
    }

    /// A semantic label stored on the node (glTF node extras {"label": ...}, as io/export.cpp
    /// writes it; assimp exposes glTF extras as node metadata), or empty.
    static std::string node_label(const aiNode* node) {
        aiString label;
        if (node->mMetaData && node->mMetaData->Get("label", label)) return label.C_Str();
        return {};
    }

    /// Every node of the hierarchy in pre-order (a node, then its children in order), on an
    /// explicit stack: a file's nesting depth never reaches the call stack. Throws Error(format)
    /// past kMaxNodeDepth levels.
    void visit_all(const aiNode* root) {
        struct Pending {
            const aiNode* node;
            Eigen::Matrix4d parent;
            std::string path;
            std::size_t depth;
        };
        std::vector<Pending> stack;
        stack.push_back({root, Eigen::Matrix4d::Identity(), "", 1});
        while (!stack.empty()) {
            Pending p = std::move(stack.back());
            stack.pop_back();
            if (p.depth > kMaxNodeDepth)
                throw Error(ErrorKind::format, file + ": node hierarchy deeper than " +
                                                   std::to_string(kMaxNodeDepth) + " levels");
            Eigen::Matrix4d global;
            std::string here;
            visit(p.node, p.parent, p.path, global, here);
            for (unsigned c = p.node->mNumChildren; c-- > 0;)
                stack.push_back({p.node->mChildren[c], global, here, p.depth + 1});
        }
    }

    /// The root node partasm's glTF writer adds to put a scene in metres and +Y up (io/scene.h
    /// kUnitNodeName): recognised by its name and extras, its units and up axis become the
    /// scene's again. Returns whether `node` is one.
    bool take_unit_node(const aiNode* node) {
        if (std::string_view(node->mName.C_Str()) != kUnitNodeName || !node->mMetaData ||
            node->mNumMeshes > 0)
            return false;
        double unit = 0;
        float unit_f = 0;
        if (!node->mMetaData->Get(kUnitScaleKey, unit)) {
            if (!node->mMetaData->Get(kUnitScaleKey, unit_f)) return false;
            unit = unit_f;
        }
        if (!(unit > 0) || !std::isfinite(unit)) return false;
        aiString up;
        node->mMetaData->Get(kUpAxisKey, up);
        const std::string_view u = up.C_Str();
        scene.unit_scale = unit;
        scene.up_axis = u == "+Z" ? UpAxis::z : u == "+X" ? UpAxis::x : UpAxis::y;
        return true;
    }

    /// One node's parts; `global` and `here` return its transform and path for its children.
    void visit(const aiNode* node, const Eigen::Matrix4d& parent, const std::string& path,
               Eigen::Matrix4d& global, std::string& here) {
        if (path.empty() || path == kAssimpRootName) {
            if (take_unit_node(node)) {  // its transform is not the parts'
                global = parent;
                here = path;
                return;
            }
        }
        global = parent * to_eigen(node->mTransformation);
        const std::string node_name = sanitize_name(node->mName.C_Str());
        const std::string label = sanitize_name(node_label(node));
        here = path.empty() ? node_name : path + "/" + node_name;
        if (node->mNumMeshes > 0) {
            if (options.split == SplitPolicy::mesh) {
                for (unsigned k = 0; k < node->mNumMeshes; ++k) {
                    const aiMesh* m = ai->mMeshes[node->mMeshes[k]];
                    std::string base = node_name;
                    if (node->mNumMeshes > 1)
                        base += "_" + (m->mName.length > 0 ? sanitize_name(m->mName.C_Str())
                                                           : std::to_string(k));
                    check_limit(base, m->mNumFaces);
                    Part part;
                    part.name = unique_name(base);
                    part.label = label;
                    part.transform = global;
                    part.source = file + "#" + here;
                    append_mesh(part, m);
                    if (part.mesh.triangle_count() > 0) scene.parts.push_back(std::move(part));
                }
            } else {
                std::size_t tris = 0;
                for (unsigned k = 0; k < node->mNumMeshes; ++k)
                    tris += ai->mMeshes[node->mMeshes[k]]->mNumFaces;
                check_limit(node_name, tris);
                Part part;
                part.name = unique_name(node_name);
                part.label = label;
                part.transform = global;
                part.source = file + "#" + here;
                for (unsigned k = 0; k < node->mNumMeshes; ++k)
                    append_mesh(part, ai->mMeshes[node->mMeshes[k]]);
                if (part.mesh.triangle_count() > 0) scene.parts.push_back(std::move(part));
            }
        }
    }
};

/// Connected components of a mesh, vertices welded by exact position.
std::vector<int> triangle_components(const Mesh& mesh, int& count) {
    const auto nv = mesh.positions.rows();
    std::vector<int> weld(static_cast<std::size_t>(nv));
    std::map<std::array<float, 3>, int> first;
    for (Eigen::Index v = 0; v < nv; ++v) {
        const std::array<float, 3> key{mesh.positions(v, 0), mesh.positions(v, 1),
                                       mesh.positions(v, 2)};
        weld[v] = first.emplace(key, static_cast<int>(v)).first->second;
    }
    std::vector<int> parent(static_cast<std::size_t>(nv));
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (Eigen::Index f = 0; f < mesh.triangles.rows(); ++f) {
        const int a = find(weld[mesh.triangles(f, 0)]);
        for (int k = 1; k < 3; ++k) {
            const int b = find(weld[mesh.triangles(f, k)]);
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
        }
    }
    std::unordered_map<int, int> ids;
    std::vector<int> comp(static_cast<std::size_t>(mesh.triangles.rows()));
    for (Eigen::Index f = 0; f < mesh.triangles.rows(); ++f) {
        const int root = find(weld[mesh.triangles(f, 0)]);
        comp[f] = ids.emplace(root, static_cast<int>(ids.size())).first->second;
    }
    count = static_cast<int>(ids.size());
    return comp;
}

/// The triangles of `part` whose component is `c`, as a part of its own (same transform).
Part extract_component(const Part& part, const std::vector<int>& comp, int c) {
    const Mesh& m = part.mesh;
    Part out;
    out.transform = part.transform;
    out.label = part.label;
    out.source = part.source;
    std::vector<int> remap(static_cast<std::size_t>(m.positions.rows()), -1);
    std::vector<Eigen::Index> verts;
    std::vector<std::array<std::uint32_t, 3>> tris;
    std::vector<int> tri_mat;
    auto material_of = [&](Eigen::Index f) {
        for (const MaterialRange& r : part.materials)
            if (f >= r.first_triangle && f < r.first_triangle + r.triangle_count) return r.material;
        return -1;
    };
    for (Eigen::Index f = 0; f < m.triangles.rows(); ++f) {
        if (comp[f] != c) continue;
        std::array<std::uint32_t, 3> t;
        for (int k = 0; k < 3; ++k) {
            const auto v = m.triangles(f, k);
            if (remap[v] < 0) {
                remap[v] = static_cast<int>(verts.size());
                verts.push_back(v);
            }
            t[k] = static_cast<std::uint32_t>(remap[v]);
        }
        tris.push_back(t);
        tri_mat.push_back(part.materials.empty() ? -1 : material_of(f));
    }
    const auto nv = static_cast<Eigen::Index>(verts.size());
    out.mesh.positions.resize(nv, 3);
    if (m.normals.rows() == m.positions.rows()) out.mesh.normals.resize(nv, 3);
    if (m.uvs.rows() == m.positions.rows() && m.uvs.rows() > 0) out.mesh.uvs.resize(nv, 2);
    for (Eigen::Index i = 0; i < nv; ++i) {
        out.mesh.positions.row(i) = m.positions.row(verts[i]);
        if (out.mesh.normals.rows()) out.mesh.normals.row(i) = m.normals.row(verts[i]);
        if (out.mesh.uvs.rows()) out.mesh.uvs.row(i) = m.uvs.row(verts[i]);
    }
    out.mesh.triangles.resize(static_cast<Eigen::Index>(tris.size()), 3);
    for (std::size_t f = 0; f < tris.size(); ++f) {
        out.mesh.triangles.row(static_cast<Eigen::Index>(f)) << tris[f][0], tris[f][1], tris[f][2];
        if (!part.materials.empty()) {
            if (!out.materials.empty() && out.materials.back().material == tri_mat[f])
                ++out.materials.back().triangle_count;
            else
                out.materials.push_back({static_cast<std::uint32_t>(f), 1u, tri_mat[f]});
        }
    }
    return out;
}

void split_components(Scene& scene) {
    std::vector<Part> parts;
    std::set<std::string> used;
    for (const Part& p : scene.parts) used.insert(p.name);
    for (Part& p : scene.parts) {
        int count = 0;
        const std::vector<int> comp = triangle_components(p.mesh, count);
        if (count <= 1) {
            parts.push_back(std::move(p));
            continue;
        }
        for (int c = 0; c < count; ++c) {
            Part q = extract_component(p, comp, c);
            std::string name = p.name + "_" + std::to_string(c);
            for (int k = 1; used.count(name); ++k)
                name = p.name + "_" + std::to_string(c) + "_" + std::to_string(k);
            used.insert(name);
            q.name = name;
            parts.push_back(std::move(q));
        }
    }
    scene.parts = std::move(parts);
}

// One part per material (SplitPolicy::material): every part's triangles grouped by material,
// the groups of one material from all parts merged into the frame of the first piece found.
// Triangles without a material form one "no_material" part.
void split_materials(Scene& scene) {
    std::vector<Part> out;
    std::map<int, std::size_t> group;  // material -> index in out
    for (Part& p : scene.parts) {
        const auto tris = static_cast<std::size_t>(p.mesh.triangles.rows());
        std::vector<int> tri_material(tris, -1);
        for (const MaterialRange& r : p.materials)
            for (std::uint32_t f = r.first_triangle;
                 f < r.first_triangle + r.triangle_count && f < tris; ++f)
                tri_material[f] = r.material;
        std::map<int, int> id;  // material -> piece index, in order of first triangle
        std::vector<int> materials;
        for (int m : tri_material)
            if (id.emplace(m, int(id.size())).second) materials.push_back(m);
        std::vector<int> piece(tris);
        for (std::size_t f = 0; f < tris; ++f) piece[f] = id[tri_material[f]];
        for (std::size_t c = 0; c < materials.size(); ++c) {
            Part q = materials.size() == 1 ? std::move(p) : extract_component(p, piece, int(c));
            const int m = materials[c];
            const auto it = group.find(m);
            if (it == group.end()) {
                q.label.clear();
                group.emplace(m, out.size());
                out.push_back(std::move(q));
            } else {
                Part& g = out[it->second];
                append_part_mesh(g, q, g.transform.inverse() * q.transform);
            }
            if (materials.size() == 1) break;  // p was moved
        }
    }
    std::set<std::string> used;
    for (auto& [m, k] : group) {
        const std::string base = m >= 0 && std::size_t(m) < scene.materials.size() &&
                                         !scene.materials[std::size_t(m)].name.empty()
                                     ? sanitize_name(scene.materials[std::size_t(m)].name)
                                     : (m >= 0 ? "material_" + std::to_string(m) : "no_material");
        std::string name = base;
        for (int n = 1; used.count(name); ++n) name = base + "_" + std::to_string(n);
        used.insert(name);
        out[k].name = name;
    }
    scene.parts = std::move(out);
}

// Leaves out the materials no part's triangles use (assimp adds a default material to some
// formats, and files may hold materials of meshes no node shows), so that `info` counts what
// the model uses and every export writes only that (issue 20, item 10).
void drop_unused_materials(Scene& scene) {
    const std::vector<bool> used = used_materials(scene);
    std::vector<int> remap(scene.materials.size(), -1);
    std::vector<Material> kept;
    for (std::size_t m = 0; m < remap.size(); ++m)
        if (used[m]) {
            remap[m] = static_cast<int>(kept.size());
            kept.push_back(std::move(scene.materials[m]));
        }
    for (Part& p : scene.parts)
        for (MaterialRange& r : p.materials)
            r.material = r.material >= 0 && std::size_t(r.material) < remap.size()
                             ? remap[std::size_t(r.material)]
                             : -1;
    scene.materials = std::move(kept);
}

// The split policies that run after the node graph is read.
void split_parts(Scene& scene, SplitPolicy policy) {
    if (policy == SplitPolicy::components) split_components(scene);
    if (policy == SplitPolicy::material) split_materials(scene);
}

void check_finite(const Scene& scene, const std::string& file) {
    for (const Part& p : scene.parts) {
        if (!p.mesh.positions.allFinite())
            throw Error(ErrorKind::format,
                        file + ": part '" + p.name + "' has non-finite vertex coordinates");
        if (!p.transform.allFinite())
            throw Error(ErrorKind::format,
                        file + ": part '" + p.name + "' has a non-finite transform");
    }
}

// Parts without surface (every triangle degenerate, or a singular transform) are left out, with a
// warning naming them: nothing could be sampled, framed or seen of them, and every command
// treats them the same (docs/cli.md). A file with no part left is Error(format).
void drop_zero_area_parts(Scene& scene, const std::string& file) {
    std::vector<double> area;
    double total = 0;
    for (const Part& p : scene.parts) {
        area.push_back(surface_area(p));
        if (std::isfinite(area.back())) total += area.back();
    }
    std::vector<std::string> dropped;
    for (std::size_t i = 0; i < scene.parts.size(); ++i)
        if (!(area[i] > 1e-12 * total)) dropped.push_back(scene.parts[i].name);
    if (dropped.empty()) return;
    std::vector<Part> kept;
    for (std::size_t i = 0; i < scene.parts.size(); ++i)
        if (area[i] > 1e-12 * total) kept.push_back(std::move(scene.parts[i]));
    if (kept.empty())
        throw Error(ErrorKind::format, file + ": no part has a surface (all triangles degenerate)");
    std::string names;
    for (std::size_t i = 0; i < dropped.size() && i < 5; ++i)
        names += (i ? ", '" : "'") + dropped[i] + "'";
    if (dropped.size() > 5) names += ", ...";
    spdlog::warn("{}: {} part{} without surface area left out: {}", file, dropped.size(),
                 dropped.size() == 1 ? "" : "s", names);
    scene.parts = std::move(kept);
}

// Triangles that import loses to out-of-range indices: Error(format) under options.strict, a
// warning otherwise.
void refuse_or_warn_dropped(const std::string& file, std::uint64_t dropped,
                            const ImportOptions& options) {
    if (dropped == 0) return;
    const std::string what = std::to_string(dropped) + " triangle" + (dropped == 1 ? "" : "s") +
                             " with vertex indices past the vertex count";
    if (options.strict) throw Error(ErrorKind::format, file + ": " + what + " (--strict)");
    spdlog::warn("{}: {} dropped (--strict refuses the file)", file, what);
}

// The post-processing steps of every import (docs/architecture.md "Import"): never the ones that
// merge parts or flatten the node graph. Identical vertices are merged only for formats that
// store their data per face corner (OBJ, STL, FBX, ...); a glTF's vertex arrays are kept as the
// file holds them, so that `info` reports the file's own counts and GLB -> GLB keeps them.
constexpr unsigned kImportSteps = aiProcess_Triangulate | aiProcess_SortByPType |
                                  aiProcess_GenSmoothNormals | aiProcess_ValidateDataStructure;

unsigned import_steps(const std::string& ext) {
    return ext == "glb" || ext == "gltf" ? kImportSteps
                                         : kImportSteps | aiProcess_JoinIdenticalVertices;
}

// Points and lines dropped, normals generated at 60 degrees, no FBX pivots, animations or
// skeletons.
void configure_importer(Assimp::Importer& importer) {
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                                aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    importer.SetPropertyFloat(AI_CONFIG_PP_GSN_MAX_SMOOTHING_ANGLE, 60.0f);
    importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
    importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_ANIMATIONS, false);
    importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
}

Scene import_file(const std::string& file, const ImportOptions& options) {
    std::error_code ec;
    const auto size = fs::file_size(file, ec);
    if (ec) throw Error(ErrorKind::input, file + ": cannot read: " + ec.message());
    if (size == 0) throw Error(ErrorKind::input, file + ": empty file");
    const std::string ext = lower_extension(file);
    if (!is_importable_extension(ext))
        throw Error(ErrorKind::input, file + ": unsupported format '" +
                                          (ext.empty() ? "(no extension)" : "." + ext) + "'");

    GltfFacts gltf;
    if (ext == "glb" || ext == "gltf" || ext == "obj" || ext == "ply") {
        const std::string bytes = read_file(file);
        if (ext == "glb") gltf = check_glb(file, bytes);
        if (ext == "gltf") gltf = check_gltf(file, bytes);
        refuse_or_warn_dropped(file, gltf.dropped_triangles, options);
        if (ext == "obj")
            check_obj(file, bytes, [&](const std::string& name) {
                resolve_reference(file, name, "material library");
            });
        if (ext == "ply") check_ply(file, bytes);
    }

    Assimp::Importer importer;
    configure_importer(importer);
    const unsigned flags = import_steps(ext);
    const aiScene* ai = importer.ReadFile(file, flags);
    if (!ai || !ai->mRootNode) {
        std::string why = importer.GetErrorString();
        if (why.empty()) why = "unreadable";
        if (why.find("No meshes remaining") != std::string::npos)
            throw Error(ErrorKind::format, file + ": no triangles (only points or lines)");
        throw Error(ErrorKind::format, file + ": cannot parse: " + why);
    }

    Scene scene;
    scene.source = file;
    scene.base_dir = fs::absolute(file).parent_path().string();
    scene.format = ext;
    if (ext == "gltf" || ext == "glb") {
        scene.unit_scale = 1.0;
        scene.up_axis = UpAxis::y;
    }
    if (ai->mMetaData) {
        int up = 1;
        if (ai->mMetaData->Get("UpAxis", up))
            scene.up_axis = up == 0 ? UpAxis::x : up == 2 ? UpAxis::z : UpAxis::y;
        double unit = 0.0;
        float unit_f = 0.0f;
        if (ai->mMetaData->Get("UnitScaleFactor", unit) && unit > 0)
            scene.unit_scale = unit / 100.0;
        else if (ai->mMetaData->Get("UnitScaleFactor", unit_f) && unit_f > 0)
            scene.unit_scale = unit_f / 100.0;
    }
    for (unsigned m = 0; m < ai->mNumMaterials; ++m)
        scene.materials.push_back(convert_material(ai, ai->mMaterials[m], file, scene.base_dir));

    scene.copyright = gltf.copyright;
    scene.metadata = gltf.metadata;
    Converter conv{ai, options, file, scene, {}};
    conv.visit_all(ai->mRootNode);
    split_parts(scene, options.split);
    check_finite(scene, file);
    if (scene.triangle_count() == 0) throw Error(ErrorKind::format, file + ": no triangles");
    drop_zero_area_parts(scene, file);
    drop_unused_materials(scene);
    return scene;
}

Scene import_directory(const std::string& dir, const ImportOptions& options) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir)) {
        if (!entry.is_regular_file()) continue;
        if (is_importable_extension(lower_extension(entry.path()))) files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) throw Error(ErrorKind::input, dir + ": no model files in folder");

    Scene scene;
    scene.source = dir;
    scene.base_dir = fs::absolute(dir).string();
    scene.format = "dir";
    std::set<std::string> used;
    ImportOptions per_file = options;
    per_file.split = SplitPolicy::node;
    for (std::size_t i = 0; i < files.size(); ++i) {
        const std::string file = files[i].string();
        Scene one = import_file(file, per_file);
        if (i == 0) {
            scene.up_axis = one.up_axis;
            scene.unit_scale = one.unit_scale;
        }
        // One part per file: every node's mesh is brought into the file's frame and merged.
        Part part;
        const std::string stem = sanitize_name(files[i].stem().string());
        part.name = stem;
        for (int k = 1; used.count(part.name); ++k) part.name = stem + "_" + std::to_string(k);
        used.insert(part.name);
        part.source = file;
        const int material_base = static_cast<int>(scene.materials.size());
        for (Material& m : one.materials) {
            if (!m.base_color_texture.empty())
                m.base_color_texture = (fs::path(one.base_dir) / m.base_color_texture)
                                           .lexically_relative(scene.base_dir)
                                           .generic_string();
            scene.materials.push_back(std::move(m));
        }
        for (Part& p : one.parts) {
            for (MaterialRange& r : p.materials)
                if (r.material >= 0) r.material += material_base;
            append_part_mesh(part, p, p.transform);
        }
        if (part.mesh.triangle_count() > options.max_triangles_per_part)
            throw Error(ErrorKind::input, file + ": part '" + part.name + "' has " +
                                              std::to_string(part.mesh.triangle_count()) +
                                              " triangles, over the limit of " +
                                              std::to_string(options.max_triangles_per_part));
        scene.parts.push_back(std::move(part));
    }
    split_parts(scene, options.split);
    drop_zero_area_parts(scene, dir);
    return scene;
}

}  // namespace

bool is_importable_extension(const std::string& extension) {
    std::string ext = extension;
    if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext.empty() || kNotModels.count(ext)) return false;
    static const Assimp::Importer probe;
    return probe.IsExtensionSupported("." + ext);
}

Scene import_scene(const std::string& path, const ImportOptions& options) {
    // "LIB.sh3f#N": one entry of a furniture library (io/sh3f_library.h).
    std::string library;
    int entry = 0;
    if (split_sh3f_address(path, library, entry)) return import_sh3f_entry(path, options);
    if (is_sh3f_path(path) && fs::is_regular_file(path)) {
        open_sh3f_library(path);  // a corrupt library says so first
        throw Error(ErrorKind::input, path + ": a furniture library; name one entry as " + path +
                                          "#N (`partasm info " + path + "` lists them)");
    }
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (ec || !fs::exists(status)) throw Error(ErrorKind::input, path + ": no such file or folder");
    if (fs::is_directory(status)) return import_directory(path, options);
    if (!fs::is_regular_file(status)) throw Error(ErrorKind::input, path + ": not a regular file");
    return import_file(path, options);
}

bool is_safe_member_reference(const std::string& reference) {
    if (reference.empty() || reference[0] == '/' || reference[0] == '\\') return false;
    if (reference.size() >= 2 && reference[1] == ':') return false;  // "C:..." (and "x:" schemes)
    const auto colon = reference.find(':');
    const auto slash = reference.find_first_of("/\\");
    if (colon != std::string::npos && (slash == std::string::npos || colon < slash))
        return false;  // scheme
    std::size_t start = 0;
    while (start <= reference.size()) {
        std::size_t end = reference.find_first_of("/\\", start);
        if (end == std::string::npos) end = reference.size();
        if (reference.compare(start, end - start, "..") == 0) return false;
        start = end + 1;
    }
    return true;
}

namespace {

/// An OBJ without its two-vertex "f" lines (lines written as faces: assimp 5.2 flags such a mesh
/// as triangles and its own validation then refuses the whole file). Points and lines are
/// dropped on import anyway.
std::string drop_two_vertex_faces(const std::string& bytes) {
    std::string out;
    out.reserve(bytes.size());
    std::size_t pos = 0;
    while (pos < bytes.size()) {
        std::size_t end = bytes.find('\n', pos);
        end = end == std::string::npos ? bytes.size() : end + 1;
        std::string_view line(bytes.data() + pos, end - pos);
        pos = end;
        std::size_t i = 0;
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
        if (i + 1 < line.size() && line[i] == 'f' && (line[i + 1] == ' ' || line[i + 1] == '\t')) {
            int refs = 0;
            bool in_token = false;
            for (std::size_t k = i + 1; k < line.size(); ++k) {
                const bool blank =
                    line[k] == ' ' || line[k] == '\t' || line[k] == '\r' || line[k] == '\n';
                if (!blank && !in_token) ++refs;
                in_token = !blank;
            }
            if (refs < 3) continue;
        }
        out.append(line);
    }
    return out;
}

/// Serves the archive members a model in memory opens through assimp (the model itself, its
/// material libraries). Only members the caller's ReadMember grants are ever seen; a refused or
/// missing one is reported to assimp as absent.
class MemberIOSystem : public Assimp::IOSystem {
public:
    MemberIOSystem(const MemoryModel& model) : model_(model) {}

    bool Exists(const char* path) const override { return fetch(path) != nullptr; }
    char getOsSeparator() const override { return '/'; }
    Assimp::IOStream* Open(const char* path, const char* mode) override {
        if (std::strchr(mode, 'w') || std::strchr(mode, 'a') || std::strchr(mode, '+'))
            return nullptr;
        const std::string* bytes = fetch(path);
        if (!bytes) return nullptr;
        return new Assimp::MemoryIOStream(reinterpret_cast<const std::uint8_t*>(bytes->data()),
                                          bytes->size());
    }
    void Close(Assimp::IOStream* stream) override { delete stream; }

private:
    const std::string* fetch(const char* raw) const {
        std::string path = raw ? raw : "";
        std::replace(path.begin(), path.end(), '\\', '/');
        while (path.rfind("./", 0) == 0) path.erase(0, 2);
        for (std::size_t at; (at = path.find("//")) != std::string::npos;) path.erase(at, 1);
        if (auto it = cache_.find(path); it != cache_.end())
            return it->second ? &*it->second : nullptr;
        std::optional<std::string> bytes;
        if (path == model_.path) {
            bytes = model_.bytes;
        } else if (is_safe_member_reference(path)) {
            try {
                bytes = model_.read(path);
            } catch (const Error& e) {
                spdlog::debug("{}: {}", model_.label, e.what());
            }
        }
        auto [it, inserted] = cache_.emplace(path, std::move(bytes));
        return it->second ? &*it->second : nullptr;
    }

    const MemoryModel& model_;
    // std::map: node-based, so the bytes handed to a stream stay where they are.
    mutable std::map<std::string, std::optional<std::string>> cache_;
};

}  // namespace

Scene import_scene_from_memory(const MemoryModel& model, const ImportOptions& options) {
    const std::string& label = model.label;
    if (model.bytes.empty())
        throw Error(ErrorKind::input, label + ": empty model '" + model.path + "'");
    const std::string ext = lower_extension(model.path);
    if (!is_importable_extension(ext))
        throw Error(ErrorKind::input, label + ": unsupported model format '" + model.path + "'");
    const auto slash = model.path.rfind('/');
    const std::string folder =
        slash == std::string::npos ? std::string() : model.path.substr(0, slash);
    std::string obj_bytes;
    if (ext == "obj") {
        obj_bytes = drop_two_vertex_faces(model.bytes);
        check_obj(label, model.bytes, [&](const std::string& name) {
            if (!is_safe_member_reference(name))
                throw Error(ErrorKind::input,
                            label + ": material library '" + name +
                                "' leaves the archive folder (absolute path, scheme or '..')");
        });
    }
    GltfFacts gltf;
    if (ext == "glb") gltf = check_glb(label, model.bytes);
    refuse_or_warn_dropped(label, gltf.dropped_triangles, options);
    if (ext == "ply") check_ply(label, model.bytes);
    if (ext == "gltf")
        throw Error(ErrorKind::input,
                    label + ": glTF with external buffers is not read from an archive");

    MemoryModel served = model;  // outlives the importer, whose IOSystem refers to it
    if (ext == "obj") served.bytes = std::move(obj_bytes);
    Assimp::Importer importer;
    configure_importer(importer);
    importer.SetIOHandler(new MemberIOSystem(served));  // the importer owns and deletes it
    const unsigned flags = import_steps(ext);
    const aiScene* ai = importer.ReadFile(model.path, flags);
    if (!ai || !ai->mRootNode) {
        std::string why = importer.GetErrorString();
        if (why.empty()) why = "unreadable";
        if (why.find("No meshes remaining") != std::string::npos)
            throw Error(ErrorKind::format, label + ": no triangles (only points or lines)");
        throw Error(ErrorKind::format, label + ": cannot parse '" + model.path + "': " + why);
    }

    Scene scene;
    scene.source = label;
    scene.format = ext;
    if (ext == "glb") scene.unit_scale = 1.0;
    for (unsigned m = 0; m < ai->mNumMaterials; ++m)
        scene.materials.push_back(
            convert_material(ai, ai->mMaterials[m], label, folder, &model.read));
    scene.copyright = gltf.copyright;
    scene.metadata = gltf.metadata;
    Converter conv{ai, options, label, scene, {}};
    conv.visit_all(ai->mRootNode);
    split_parts(scene, options.split);
    check_finite(scene, label);
    if (scene.triangle_count() == 0) throw Error(ErrorKind::format, label + ": no triangles");
    drop_zero_area_parts(scene, label);
    drop_unused_materials(scene);
    return scene;
}

}  // namespace partasm::io
