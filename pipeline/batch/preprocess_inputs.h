// Finding the shapes `partasm preprocess` reads (docs/dataset.md, "Inputs").
#pragma once

#include <string>
#include <vector>

namespace partasm::pipeline {

/// One shape to preprocess.
struct InputItem {
    enum class Kind {
        model,    ///< one model file (any importable format) or a folder of part files
        partnet,  ///< a PartNet annotation folder (io/partnet.h)
    };
    Kind kind = Kind::model;
    std::string path;      ///< file or folder
    std::string id;        ///< shape id, unique within the list
    std::string category;  ///< may be empty
    std::string split;     ///< "train"/"val"/"test" when given, else empty (split by id hash)
};

struct DiscoverOptions {
    /// Overrides every category found (empty: keep what manifest / path / PartNet say).
    std::string category;
};

/// Expands the command line's INPUT arguments into items, in a fixed order: arguments in the
/// given order, and inside a folder its entries sorted by name (recursively). Rules:
/// - a folder with result_after_merging.json + objs/: one PartNet shape (id = folder name);
/// - a folder with a `partasm synth` manifest.json ({"generator", "shapes": [{"id", "file",
///   "category", ...}]}), or such a manifest.json itself: its shapes (ids, categories, and
///   "split" when present, from the manifest);
/// - any other folder: searched recursively; every file with an importable extension is one
///   shape with id = its path relative to the argument without extension ("chair/c_01") and
///   category = its parent folder's name (none for files directly in the argument);
/// - a file ending in .txt or .list: a list file, one input per line (relative to the list's
///   folder), optionally followed by a tab, a category, a tab and a split; '#' starts a comment;
/// - another file: one shape, id = file stem.
/// Repeated ids get "_2", "_3", ... appended. Throws Error(input) for an argument that does not
/// exist or a list/manifest that cannot be read, Error(format) for a malformed manifest.
std::vector<InputItem> discover_inputs(const std::vector<std::string>& arguments,
                                       const DiscoverOptions& options = {});

}  // namespace partasm::pipeline
