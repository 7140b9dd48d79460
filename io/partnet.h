// PartNet's annotation layout: `<anno_id>/objs/*.obj` plus `result_after_merging.json`, the
// part hierarchy whose nodes name the OBJ files they consist of ("objs": ["new-0", ...]).
#pragma once

#include <string>

#include "io/import.h"
#include "io/scene.h"

namespace partasm::io {

/// Whether `dir` looks like one PartNet annotation (has result_after_merging.json and objs/).
bool is_partnet_dir(const std::string& dir);

/// A PartNet shape as read from its folder.
struct PartNetShape {
    Scene scene;           ///< one part per LEAF of the hierarchy (the finest level, as DGL-Net)
    std::string anno_id;   ///< the folder name
    std::string category;  ///< the root node's "name" ("chair"), lower case; may be empty
};

/// Reads the leaf parts of a PartNet annotation folder. Each leaf becomes one part named
/// "<name>_<id>" (node name and id from the hierarchy) with Part::label = the node's name and
/// Part::source = the leaf's first OBJ file; its OBJ files are merged in scene coordinates
/// (PartNet's OBJs share one frame). Throws Error(input) when the folder or a referenced OBJ is
/// missing, Error(format) when the hierarchy is malformed or has no leaf with geometry; import
/// errors of the OBJs propagate with the folder as context.
PartNetShape import_partnet(const std::string& dir, const ImportOptions& options = {});

}  // namespace partasm::io
