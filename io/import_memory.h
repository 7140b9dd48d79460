// Reading a model that lives in memory (a member of an archive), with the files it references
// (OBJ material libraries, textures) served by the caller: nothing is written to disk.
#pragma once

#include <functional>
#include <string>

#include "io/import.h"
#include "io/scene.h"

namespace partasm::io {

/// Returns the bytes of a file the model references, by its path inside the archive (already
/// joined to the model's folder, '/'-separated), or throws Error(input) when the path is refused
/// or missing. Called from one thread at a time.
using ReadMember = std::function<std::string(const std::string& path)>;

/// What a model in memory is and where it sits.
struct MemoryModel {
    std::string label;  ///< names the model in messages and Part::source ("LIB.sh3f#3")
    std::string
        path;  ///< its path inside the archive ("dir/chair.obj"); the extension picks the reader
    std::string bytes;  ///< its contents
    ReadMember read;    ///< serves the files it references
};

/// Like import_scene, for a model in memory: the same pre-checks (an OBJ's coordinates are
/// finite, its material libraries are relative paths without "..", no scheme) and the same
/// assimp post-processing and part policies. Textures are read through `read` and carried as
/// embedded images (Material::base_color_image; PNG and JPEG only, others are dropped with a
/// warning). Scene::source is the label, Scene::base_dir empty.
///
/// Throws Error(input) for a refused reference or a part over the triangle limit, Error(format)
/// when the model cannot be parsed, has no triangles or non-finite coordinates; messages start
/// with the label.
Scene import_scene_from_memory(const MemoryModel& model, const ImportOptions& options = {});

/// Whether an archive-relative reference is acceptable: not empty, not absolute ('/' or '\'
/// first, a drive letter), no scheme ("http:"), no ".." component. Glues nothing; used for the
/// paths a model writes (mtllib, map_Kd) and the catalog's model paths.
bool is_safe_member_reference(const std::string& reference);

}  // namespace partasm::io
