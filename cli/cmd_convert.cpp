// partasm convert IN OUT: any importable model to glTF/GLB/OBJ, one node per part.
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <iostream>

#include "cli/command.h"
#include "cli/import_options.h"
#include "io/export.h"
#include "io/import.h"

namespace partasm::cli {
namespace {

struct ConvertArgs {
    std::string in, out;
    bool json = false;
    ImportFlags import;
};

PARTASM_COMMAND(
    "convert", "Convert a model to .glb, .gltf or .obj, one node per part", 20,
    [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
        auto args = std::make_shared<ConvertArgs>();
        app.add_option("IN", args->in, "Model file or folder of part files")->required();
        app.add_option("OUT", args->out, "Output file: .glb, .gltf (+ .bin) or .obj (+ .mtl)")
            ->required();
        app.add_flag("--json", args->json,
                     "Print a summary as JSON (input, output, parts, triangles, vertices, units)");
        add_import_flags(app, args->import);
        return [args] {
            io::export_format_for(args->out);  // refuse a bad extension before reading
            const io::Scene s = io::import_scene(args->in, args->import.options());
            io::export_scene(s, args->out);
            spdlog::info("wrote {} ({} parts, {} triangles)", args->out, s.parts.size(),
                         s.triangle_count());
            if (args->json)
                std::cout << nlohmann::ordered_json{{"input", args->in},
                                                    {"output", args->out},
                                                    {"parts", s.parts.size()},
                                                    {"triangles", s.triangle_count()},
                                                    {"vertices", s.vertex_count()},
                                                    {"source_unit_scale", s.unit_scale}}
                                 .dump(2)
                          << "\n";
            return 0;
        };
    });

}  // namespace
}  // namespace partasm::cli
