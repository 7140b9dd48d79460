// partasm scramble FILE -o KIT [--seed S] [--report truth.json]: every part moved by its own
// random rigid motion, with the true kit -> assembled transforms.
#include <spdlog/spdlog.h>

#include <iostream>

#include "cli/command.h"
#include "cli/geometry_json.h"
#include "cli/import_options.h"
#include "io/atomic_file.h"
#include "io/export.h"
#include "io/error.h"
#include "io/import.h"
#include "pipeline/geometry/scramble.h"

namespace partasm::cli {
namespace {

struct ScrambleArgs {
    std::string file, out, report;
    std::uint64_t seed = 0;
    bool no_rotate = false;
    bool shuffle_order = false;
    bool json = false;
    double translation_range = pipeline::ScrambleOptions{}.translation_range;
    ImportFlags import;
};

PARTASM_COMMAND(
    "scramble", "Turn an assembled model into a kit: each part moved by a random rigid motion", 32,
    [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
        auto args = std::make_shared<ScrambleArgs>();
        add_scene_in_out_args(app, args->file, args->out);
        app.add_option("--seed", args->seed, "Random seed")->capture_default_str();
        app.add_option(
            "--report", args->report,
            "JSON with each part's true kit -> assembled transform ('-': standard output)");
        app.add_flag("--no-rotate", args->no_rotate, "Translate only");
        app.add_flag("--shuffle-order", args->shuffle_order,
                     "Also write the parts in a random order (kits come in any order)");
        app.add_option(
               "--translation-range", args->translation_range,
               "Largest offset per axis, as a fraction of the model's bounding-box diagonal")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_flag("--json", args->json,
                     "Print a summary as JSON (input, output, parts, seed, report)");
        add_import_flags(app, args->import);
        return [args] {
            if (args->json && args->report == "-")
                throw Error(ErrorKind::usage,
                            "scramble: --json and --report - both write to standard output");
            io::export_format_for(args->out);
            const io::Scene scene = io::import_scene(args->file, args->import.options());
            pipeline::ScrambleOptions o;
            o.rotate = !args->no_rotate;
            o.translation_range = args->translation_range;
            o.shuffle_order = args->shuffle_order;
            const pipeline::ScrambledScene kit = pipeline::scramble_scene(scene, args->seed, o);
            io::export_scene(kit.kit, args->out);
            if (!args->report.empty()) {
                nlohmann::ordered_json j;
                j["source"] = scene.source;
                j["seed"] = args->seed;
                j["units"] = "file units, scene frame";
                j["parts"] = nlohmann::ordered_json::array();
                for (std::size_t i = 0; i < kit.kit.parts.size(); ++i)  // kit order
                    j["parts"].push_back(nlohmann::ordered_json{
                        {"name", kit.kit.parts[i].name},
                        {"kit_to_assembled", matrix_json(kit.kit_to_assembled[i])},
                        {"pose", pose_json(kit.kit_to_assembled[i])}});
                io::write_text_output(args->report, j.dump(2) + "\n");
            }
            spdlog::info("wrote {} ({} parts scrambled, seed {})", args->out, scene.parts.size(),
                         args->seed);
            if (args->json)
                std::cout << nlohmann::ordered_json{{"input", args->file},
                                                    {"output", args->out},
                                                    {"parts", scene.parts.size()},
                                                    {"seed", args->seed},
                                                    {"rotated", !args->no_rotate},
                                                    {"shuffled", args->shuffle_order},
                                                    {"report", args->report}}
                                 .dump(2)
                          << "\n";
            return 0;
        };
    });

}  // namespace
}  // namespace partasm::cli
