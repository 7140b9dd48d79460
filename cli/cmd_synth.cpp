// partasm synth --category chair|table|lamp|storage|bed|sofa|all --count N --seed S --out-dir DIR [--stats]
// [--json]: procedural PartNet-like furniture with ground truth (docs/dataset.md, "synth").
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>

#include "cli/command.h"
#include "cli/option_alias.h"
#include "io/error.h"
#include "pipeline/synth/synth.h"

namespace partasm::cli {
namespace {

struct SynthArgs {
    std::string category = "all";
    int count = 100;
    std::uint64_t seed = 0;
    std::string out;
    bool stats = false;
    bool json = false;
};

PARTASM_COMMAND(
    "synth", "Generate procedural multi-part furniture (GLB per shape + manifest.json)", 60,
    [](CLI::App& app, const GlobalOptions& global) -> std::function<int()> {
        auto args = std::make_shared<SynthArgs>();
        app.add_option("--category", args->category, "chair, table, lamp, storage, bed, sofa or all")
            ->capture_default_str()
            ->check(CLI::IsMember({"chair", "table", "lamp", "storage", "bed", "sofa", "all"}));
        app.add_option("--count", args->count, "Shapes per category")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--seed", args->seed, "Data-set seed (same seed: byte-identical files)")
            ->capture_default_str();
        app.add_option("--out-dir", args->out,
                       "Output folder for <id>.glb and manifest.json (optional with --stats)");
        add_deprecated_alias(app, "--out", "--out-dir", args->out);
        app.add_flag("--stats", args->stats,
                     "Print part-count histograms, copy-group sizes and variant coverage");
        app.add_flag("--json", args->json, "Print the statistics as JSON");
        return [args, &global] {
            if (args->out.empty() && !args->stats && !args->json)
                throw Error(ErrorKind::usage, "synth: give --out-dir DIR and/or --stats");
            pipeline::synth::SynthOptions o;
            if (args->category != "all")
                o.categories = {pipeline::synth::category_from_string(args->category)};
            o.count = args->count;
            o.seed = args->seed;
            o.out_dir = args->out;
            o.threads = global.threads;
            const pipeline::synth::SynthStats st = pipeline::synth::generate_dataset(o);
            spdlog::info("synth: {} shapes in {:.2f} s ({:.0f} shapes/s){}", st.shapes, st.seconds,
                         st.seconds > 0 ? st.shapes / st.seconds : 0.0,
                         args->out.empty() ? "" : " -> " + args->out);
            if (args->json)
                std::cout << pipeline::synth::format_stats_json(st) << "\n";
            else if (args->stats)
                std::cout << pipeline::synth::format_stats_text(st);
            return 0;
        };
    });

}  // namespace
}  // namespace partasm::cli
