// count_out_of_range_triangles: glTF index accessors read straight from their buffers.
#include "io/gltf_indices.h"

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

namespace partasm::io {

namespace {

using nlohmann::json;

// The unsigned index values of accessor `a`, or nothing when it has no bufferView or an index
// component type glTF does not allow (5121, 5123, 5125).
std::vector<std::uint32_t> read_indices(
    const json& doc, std::size_t a, const std::function<std::string_view(std::size_t)>& buffer) {
    const json& acc = doc["accessors"][a];
    if (!acc.contains("bufferView")) return {};
    const int ctype = acc.value("componentType", 0);
    const std::size_t size = ctype == 5121 ? 1 : ctype == 5123 ? 2 : ctype == 5125 ? 4 : 0;
    if (size == 0) return {};
    const json& view = doc["bufferViews"][acc.value("bufferView", std::size_t(0))];
    const std::string_view bytes = buffer(view.value("buffer", std::size_t(0)));
    const std::size_t stride = std::max<std::size_t>(size, view.value("byteStride", size));
    const std::size_t start =
        view.value("byteOffset", std::size_t(0)) + acc.value("byteOffset", std::size_t(0));
    const std::size_t count = acc.value("count", std::size_t(0));
    std::vector<std::uint32_t> out;
    out.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        const std::size_t at = start + i * stride;
        if (at + size > bytes.size()) break;  // the bounds checks make this unreachable
        std::uint32_t v = 0;
        std::memcpy(&v, bytes.data() + at, size);  // little-endian, as every build platform
        out.push_back(v);
    }
    return out;
}

// Triangles of one primitive with an index >= vertices.
std::uint64_t count_in_primitive(const std::vector<std::uint32_t>& idx, int mode,
                                 std::uint64_t vertices) {
    const auto bad = [&](std::size_t a, std::size_t b, std::size_t c) {
        return idx[a] >= vertices || idx[b] >= vertices || idx[c] >= vertices;
    };
    std::uint64_t n = 0;
    if (mode == 4)
        for (std::size_t t = 0; t + 2 < idx.size(); t += 3) n += bad(t, t + 1, t + 2);
    else if (mode == 5)
        for (std::size_t t = 0; t + 2 < idx.size(); ++t) n += bad(t, t + 1, t + 2);
    else if (mode == 6)
        for (std::size_t t = 1; t + 1 < idx.size(); ++t) n += bad(0, t, t + 1);
    return n;
}

}  // namespace

std::uint64_t count_out_of_range_triangles(
    const json& doc, const std::function<std::string_view(std::size_t)>& buffer) {
    const auto meshes = doc.find("meshes");
    const auto accessors = doc.find("accessors");
    if (meshes == doc.end() || !meshes->is_array() || accessors == doc.end() ||
        !accessors->is_array())
        return 0;
    const auto accessor = [&](const json& j) -> std::optional<std::size_t> {
        if (!j.is_number_integer() || j.get<std::int64_t>() < 0 ||
            j.get<std::uint64_t>() >= accessors->size())
            return std::nullopt;
        return j.get<std::size_t>();
    };
    std::uint64_t dropped = 0;
    for (const json& mesh : *meshes) {
        if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array())
            continue;
        for (const json& prim : mesh["primitives"]) {
            if (!prim.is_object() || !prim.contains("indices") || !prim.contains("attributes"))
                continue;
            const int mode = prim.value("mode", 4);
            const json& attrs = prim["attributes"];
            if (!attrs.is_object() || !attrs.contains("POSITION")) continue;
            const auto pos = accessor(attrs["POSITION"]);
            const auto ind = accessor(prim["indices"]);
            if (!pos || !ind) continue;
            const std::uint64_t vertices = (*accessors)[*pos].value("count", std::uint64_t(0));
            dropped += count_in_primitive(read_indices(doc, *ind, buffer), mode, vertices);
        }
    }
    return dropped;
}

}  // namespace partasm::io
