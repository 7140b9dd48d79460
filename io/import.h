// Reading scenes (3D asset files): every format assimp reads (glTF/GLB, OBJ, FBX, PLY, STL, DAE,
// 3MF, ...), or a folder of part files (one part per file, e.g. PartNet's objs/*.obj).
#pragma once

#include <cstddef>
#include <string>

#include "io/scene.h"

namespace partasm::io {

/// How the meshes of a file become parts.
enum class SplitPolicy {
    node,        ///< one part per node that carries meshes (its meshes merged); the default
    mesh,        ///< one part per mesh instance (node x mesh): files split by material
    components,  ///< one part per connected component of each node's geometry (welded by position)
    /// one part per material: all the geometry of one material, whatever node it is in, merged
    /// (how furniture libraries split their models; named after the material)
    material,
};

/// Parses "node" / "mesh" / "components" / "material"; throws Error(usage) otherwise.
SplitPolicy parse_split_policy(const std::string& text);
const char* to_string(SplitPolicy policy);

struct ImportOptions {
    /// How meshes become parts (default: one part per mesh node).
    SplitPolicy split = SplitPolicy::node;
    /// A part with more triangles than this is refused as input error (default 5 million).
    std::size_t max_triangles_per_part = 5'000'000;
    /// Furniture-library entries (io/sh3f_library.h): parts whose surface area is below this share
    /// of the object's are merged into the part they touch or lie nearest to (default 0.5 %; 0
    /// keeps every part). Other inputs keep their parts as they are.
    double min_part_area_share = 0.005;
    /// Refuse, as Error(format), a file that would lose data on import: glTF/GLB triangles whose
    /// indices point past their vertex count (default off: they are dropped with a warning).
    bool strict = false;
};

/// Reads a scene file (one 3D asset), a folder of part files, or one entry of a furniture library
/// ("LIB.sh3f#N", io/sh3f_library.h: placed in metres, Y up, bottom at y = 0).
///
/// Parts keep their names (made unique by appending "_1", "_2", ...), meshes stay in node-local
/// coordinates with the node's global transform in Part::transform, units and up axis as in the
/// file. Before assimp sees a file it is checked: it exists and is not empty, a GLB container is
/// complete, and every buffer/image/material-library reference stays inside the file's folder
/// (io/uri_policy.h); references outside are refused, never opened.
///
/// Throws Error(input) when the path cannot be read, is empty, refers outside its folder or has a
/// part over the triangle limit; Error(format) when it is malformed, has no triangles or has
/// non-finite coordinates. Messages start with the path.
Scene import_scene(const std::string& path, const ImportOptions& options = {});

/// Whether the extension (with or without dot, any case) is a format import_scene reads.
bool is_importable_extension(const std::string& extension);

}  // namespace partasm::io
