// Command-line options shared by every command that reads models.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "io/import.h"

namespace partasm::cli {

/// Import options as parsed from --split, --max-triangles and --min-part-area.
struct ImportFlags {
    std::string split = "node";
    std::size_t max_triangles = io::ImportOptions{}.max_triangles_per_part;
    double min_part_area_share = io::ImportOptions{}.min_part_area_share;
    bool strict = io::ImportOptions{}.strict;

    io::ImportOptions options() const {
        io::ImportOptions o;
        o.split = io::parse_split_policy(split);
        o.max_triangles_per_part = max_triangles;
        o.min_part_area_share = min_part_area_share;
        o.strict = strict;
        return o;
    }
};

/// Declares the positional FILE (a scene file or a folder of part files), required.
inline void add_scene_file_arg(
    CLI::App& app, std::string& file,
    const std::string& help = "Model file, folder of part files or LIB.sh3f#N") {
    app.add_option("FILE", file, help)->required();
}

/// Declares FILE and the required -o/--output of a command that writes one scene
/// ("Output .glb, .gltf or .obj").
inline void add_scene_in_out_args(CLI::App& app, std::string& file, std::string& out) {
    add_scene_file_arg(app, file);
    app.add_option("-o,--output", out, "Output .glb, .gltf or .obj")->required();
}

/// Declares --split, --max-triangles, --min-part-area and --strict on app, writing into flags.
inline void add_import_flags(CLI::App& app, ImportFlags& flags) {
    app.add_option(
           "--split", flags.split,
           "How meshes become parts: node (one part per mesh node), mesh (per mesh, e.g. per "
           "material), components (per connected component), material (one part per material, "
           "across nodes: as furniture libraries group their pieces)")
        ->capture_default_str()
        ->check(CLI::IsMember({"node", "mesh", "components", "material"}));
    app.add_option("--max-triangles", flags.max_triangles,
                   "Refuse parts with more triangles than this")
        ->capture_default_str();
    app.add_option(
           "--min-part-area", flags.min_part_area_share,
           "Furniture-library entries (LIB.sh3f#N): merge parts below this share of the surface "
           "area into the part they touch or lie nearest to (0: keep all)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    app.add_flag("--strict", flags.strict,
                 "Nothing lost silently: refuse a file whose import would drop triangles (vertex "
                 "indices past the vertex count), and in batch mode exit non-zero when any input "
                 "fails");
}

}  // namespace partasm::cli
