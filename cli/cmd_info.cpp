// partasm info FILE [--json]: parts, counts, bounds, materials, units and up axis.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/import_options.h"
#include "io/import.h"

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
    j["unit_scale_m"] = s.unit_scale > 0 ? nlohmann::ordered_json(s.unit_scale) : nlohmann::ordered_json();
    j["vertices"] = s.vertex_count();
    j["triangles"] = s.triangle_count();
    j["bounds"] = bounds_json(io::world_bounds(s));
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
        nlohmann::ordered_json mj = {{"name", m.name},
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
    fmt::print("bounds [{:.4g} {:.4g} {:.4g}] .. [{:.4g} {:.4g} {:.4g}]\n", b.min.x(), b.min.y(), b.min.z(),
               b.max.x(), b.max.y(), b.max.z());
    std::size_t w = 4;
    for (const io::Part& p : s.parts) w = std::max(w, p.name.size());
    fmt::print("{:<{}}  {:>9}  {:>9}  {:>8}  {}\n", "part", w, "vertices", "triangles", "material", "size");
    for (const io::Part& p : s.parts) {
        const Eigen::Vector3d sz = io::world_bounds(p).size();
        const int m = p.material();
        const std::string mat = m >= 0 ? (s.materials[m].name.empty() ? std::to_string(m) : s.materials[m].name) : "-";
        fmt::print("{:<{}}  {:>9}  {:>9}  {:>8}  {:.4g} x {:.4g} x {:.4g}\n", p.name, w, p.mesh.vertex_count(),
                   p.mesh.triangle_count(), mat, sz.x(), sz.y(), sz.z());
    }
}

struct InfoArgs {
    std::string file;
    bool json = false;
    ImportFlags import;
};

PARTASM_COMMAND("info", "Print the parts, counts, bounds, materials, units and up axis of a model", 10,
                [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
                    auto args = std::make_shared<InfoArgs>();
                    add_scene_file_arg(app, args->file);
                    app.add_flag("--json", args->json, "Print JSON instead of text");
                    add_import_flags(app, args->import);
                    return [args] {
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
