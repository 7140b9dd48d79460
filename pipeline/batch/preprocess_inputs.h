// Finding the shapes `partasm preprocess` reads (docs/dataset.md, "Inputs").
#pragma once

#include <string>
#include <vector>

#include "io/dataset.h"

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
    io::ShapeAttribution attribution;  ///< furniture-library entries: where it came from
};

struct DiscoverOptions {
    /// Overrides every category found (empty: keep what manifest / path / PartNet say).
    std::string category;
    /// Furniture libraries: also the entries outside our categories (io::furniture_category),
    /// with category empty. Default: they are left out.
    bool all_categories = false;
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
///   folder), optionally followed by a tab, a category, a tab and a split; '#' at the start of
///   a line or after a blank starts a comment (so "LIB.sh3f#3" names an entry);
/// - "LIB.sh3f#N": that entry of a library (kept whatever its category);
/// - a furniture library (LIB.sh3f, also inside a folder such as /usr/share/sweethome3d/furniture):
///   one shape per catalog entry in our categories (all with `all_categories`), path "LIB.sh3f#N",
///   id "<library stem>/<catalog id after '#'>", our category, split by fnv1a_64 of the catalog
///   id (the same whatever libraries are given), attribution from the catalog. A library that
///   cannot be read stays one item (its path), which then fails and is recorded;
/// - another file: one shape, id = file stem.
/// Repeated ids get "_2", "_3", ... appended. Throws Error(input) for an argument that does not
/// exist or a list/manifest that cannot be read, Error(format) for a malformed manifest.
std::vector<InputItem> discover_inputs(const std::vector<std::string>& arguments,
                                       const DiscoverOptions& options = {});

}  // namespace partasm::pipeline
