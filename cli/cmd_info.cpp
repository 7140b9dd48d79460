// partasm info FILE [--json]: parts, counts, bounds, materials, units and up axis; for a
// furniture library (LIB.sh3f) its entries with their attribution.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/import_options.h"
#include "io/error.h"
#include "io/import.h"
#include "io/sh3f_library.h"

namespace partasm::cli {
namespace {

nlohmann::ordered_json bounds_json(const io::Bounds& b) {
    return {{"min", {b.min.x(), b.min.y(), b.min.z()}}, {"max", {b.max.x(), b.max.y(), b.max.z()}}};
}

nlohmann::ordered_json scene_json(const io::Scene& s) {
    nlohmann::ordered_json j;
    j["file"] = s.source;
    j["format"] = s.format;
    j["up_axis"] = io::to_string(s.up_axis);
    j["unit_scale_m"] =
        s.unit_scale > 0 ? nlohmann::ordered_json(s.unit_scale) : nlohmann::ordered_json();
    j["vertices"] = s.vertex_count();
    j["triangles"] = s.triangle_count();
    j["bounds"] = bounds_json(io::world_bounds(s));
    if (!s.copyright.empty()) j["copyright"] = s.copyright;
    for (const auto& [key, value] : s.metadata) j["source_metadata"][key] = value;
    j["parts"] = nlohmann::ordered_json::array();
    for (const io::Part& p : s.parts) {
        nlohmann::ordered_json pj = {{"name", p.name},
                                     {"vertices", p.mesh.vertex_count()},
                                     {"triangles", p.mesh.triangle_count()},
                                     {"material", p.material()},
                                     {"bounds", bounds_json(io::world_bounds(p))}};
        if (!p.label.empty()) pj["label"] = p.label;
        j["parts"].push_back(pj);
    }
    j["materials"] = nlohmann::ordered_json::array();
    for (const io::Material& m : s.materials) {
        nlohmann::ordered_json mj = {
            {"name", m.name},
            {"base_color", {m.base_color[0], m.base_color[1], m.base_color[2], m.base_color[3]}}};
        if (!m.base_color_texture.empty()) mj["texture"] = m.base_color_texture;
        j["materials"].push_back(mj);
    }
    return j;
}

void print_text(const io::Scene& s) {
    const io::Bounds b = io::world_bounds(s);
    fmt::print("{}: {} parts, {} vertices, {} triangles, {} materials\n", s.source, s.parts.size(),
               s.vertex_count(), s.triangle_count(), s.materials.size());
    fmt::print("format {}, up {}, units {}\n", s.format, io::to_string(s.up_axis),
               s.unit_scale > 0 ? fmt::format("{} m", s.unit_scale) : std::string("unknown"));
    fmt::print("bounds [{:.4g} {:.4g} {:.4g}] .. [{:.4g} {:.4g} {:.4g}]\n", b.min.x(), b.min.y(),
               b.min.z(), b.max.x(), b.max.y(), b.max.z());
    if (!s.copyright.empty()) fmt::print("attribution {}\n", s.copyright);
    std::size_t w = 4;
    for (const io::Part& p : s.parts) w = std::max(w, p.name.size());
    fmt::print("{:<{}}  {:>9}  {:>9}  {:>8}  {}\n", "part", w, "vertices", "triangles", "material",
               "size");
    for (const io::Part& p : s.parts) {
        const Eigen::Vector3d sz = io::world_bounds(p).size();
        const int m = p.material();
        const std::string mat =
            m >= 0 ? (s.materials[m].name.empty() ? std::to_string(m) : s.materials[m].name) : "-";
        fmt::print("{:<{}}  {:>9}  {:>9}  {:>8}  {:.4g} x {:.4g} x {:.4g}\n", p.name, w,
                   p.mesh.vertex_count(), p.mesh.triangle_count(), mat, sz.x(), sz.y(), sz.z());
    }
}

/// `info LIB.sh3f`: every catalog entry, imported and placed as `LIB.sh3f#N` would be (parts
/// after small-part merging, triangles), with its attribution. An entry that cannot be read is
/// listed with its error and null counts; the library itself must be readable.
nlohmann::ordered_json library_json(const io::Sh3fLibrary& lib, const io::ImportOptions& import) {
    using nlohmann::ordered_json;
    const io::Sh3fCatalog& c = lib.catalog();
    ordered_json j;
    j["file"] = c.file;
    j["library"] = c.name;
    j["license"] = c.license;
    j["entries"] = ordered_json::array();
    for (const io::Sh3fEntry& e : c.entries) {
        ordered_json ej;
        ej["index"] = e.index;
        ej["id"] = e.id;
        ej["name"] = e.name;
        ej["catalog_category"] = e.catalog_category;
        ej["category"] = e.category.empty() ? ordered_json() : ordered_json(e.category);
        ej["parts"] = nullptr;
        ej["triangles"] = nullptr;
        ej["width_m"] = ej["depth_m"] = ej["height_m"] = nullptr;
        try {
            const io::Sh3fPlacement p = io::sh3f_placement(c, e);
            ej["width_m"] = p.size_m.x();
            ej["depth_m"] = p.size_m.z();
            ej["height_m"] = p.size_m.y();
            const io::Scene s = lib.import_entry(e.index, import);
            ej["parts"] = s.parts.size();
            ej["triangles"] = s.triangle_count();
        } catch (const Error& err) {
            ej["error"] = err.what();
        }
        ej["creator"] = e.creator;
        ej["license"] = c.license;
        j["entries"].push_back(ej);
    }
    return j;
}

void print_library(const nlohmann::ordered_json& j) {
    std::size_t with_category = 0, failed = 0;
    for (const auto& e : j["entries"]) {
        with_category += !e["category"].is_null();
        failed += e.contains("error");
    }
    fmt::print("{}: {} ({}), {} entries, {} in our categories, {} unreadable\n",
               j["file"].get<std::string>(), j["library"].get<std::string>(),
               j["license"].get<std::string>(), j["entries"].size(), with_category, failed);
    fmt::print("{:>5}  {:<32}  {:<16}  {:<8}  {:>5}  {:>9}  {:>20}  {}\n", "index", "name",
               "catalog", "category", "parts", "triangles", "w x d x h (m)", "creator");
    for (const auto& e : j["entries"]) {
        auto num = [](const nlohmann::ordered_json& v) {
            return v.is_null() ? std::string("-") : v.dump();
        };
        const std::string size =
            e["width_m"].is_null()
                ? std::string("-")
                : fmt::format("{:.2f} x {:.2f} x {:.2f}", e["width_m"].get<double>(),
                              e["depth_m"].get<double>(), e["height_m"].get<double>());
        fmt::print(
            "{:>5}  {:<32.32}  {:<16.16}  {:<8}  {:>5}  {:>9}  {:>20}  {}{}\n",
            e["index"].get<int>(), e["name"].get<std::string>(),
            e["catalog_category"].get<std::string>(),
            e["category"].is_null() ? std::string("-") : e["category"].get<std::string>(),
            num(e["parts"]), num(e["triangles"]), size, e["creator"].get<std::string>(),
            e.contains("error") ? "  error: " + e["error"].get<std::string>() : std::string());
    }
}

struct InfoArgs {
    std::string file;
    bool json = false;
    ImportFlags import;
};

PARTASM_COMMAND(
    "info", "Print the parts, counts, bounds, materials, units and up axis of a model", 10,
    [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
        auto args = std::make_shared<InfoArgs>();
        add_scene_file_arg(
            app, args->file,
            "Model file, folder of part files, furniture library (LIB.sh3f, or Sweet Home 3D's "
            "sweethome3d.jar: its entries) or LIB.sh3f#N");
        app.add_flag("--json", args->json, "Print JSON instead of text");
        add_import_flags(app, args->import);
        app.footer(
            "Vertices are those the file holds for glTF/GLB; for formats that index per face "
            "corner (OBJ, STL, FBX, ...) the distinct corners, identical ones merged. Materials "
            "are those the parts use.");
        return [args] {
            if (io::is_sh3f_path(args->file)) {
                const auto lib = io::open_sh3f_library(args->file);
                const auto j = library_json(*lib, args->import.options());
                if (args->json)
                    std::cout << j.dump(2) << "\n";
                else
                    print_library(j);
                return 0;
            }
            const io::Scene s = io::import_scene(args->file, args->import.options());
            if (args->json)
                std::cout << scene_json(s).dump(2) << "\n";
            else
                print_text(s);
            return 0;
        };
    });

}  // namespace
}  // namespace partasm::cli
