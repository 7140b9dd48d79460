// Triangles a glTF file loses on import: those whose vertex indices point past their primitive's
// vertex count. assimp drops such triangles without a word; import_scene counts them first so
// that it can warn, or refuse under ImportOptions::strict.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace partasm::io {

/// Counts, over every mesh primitive of a glTF document whose mode is triangles (4, the default),
/// triangle strip (5) or triangle fan (6), the triangles with an index >= the count of the
/// primitive's POSITION accessor. `buffer(i)` returns buffer i's bytes. The document must have
/// passed the bounds checks of import (every accessor inside its bufferView, every view inside
/// its buffer); primitives without indices or POSITION, and accessors without a bufferView,
/// lose nothing and are skipped. Each mesh is counted once, however many nodes use it.
std::uint64_t count_out_of_range_triangles(
    const nlohmann::json& doc, const std::function<std::string_view(std::size_t)>& buffer);

}  // namespace partasm::io
