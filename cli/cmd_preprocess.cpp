// partasm preprocess INPUT... --out-dir DATASET: models -> sharded training data (docs/dataset.md).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/option_alias.h"
#include "cli/batch_flags.h"
#include "cli/import_options.h"
#include "io/error.h"
#include "pipeline/batch/preprocess.h"

namespace partasm::cli {
namespace {

struct PreprocessArgs {
    std::vector<std::string> inputs;
    std::string out;
    int points = pipeline::RecordOptions{}.points;
    std::size_t max_parts = pipeline::RecordOptions{}.max_parts;
    std::string format = "hdf5";
    std::string category;
    bool all_categories = false;
    std::uint64_t seed = 0;
    std::string sample_mode = "outer";
    bool random_subset = false;
    BatchFlags batch;
    bool json = false;
    ImportFlags import;
};

int run(const PreprocessArgs& a, const GlobalOptions& global) {
    if (a.out.empty()) throw Error(ErrorKind::usage, "preprocess: --out-dir DIR is required");
    pipeline::PreprocessOptions o;
    o.inputs = a.inputs;
    o.out = a.out;
    o.format = io::parse_dataset_format(a.format);
    o.record.points = a.points;
    o.record.max_parts = a.max_parts;
    o.record.sample_mode = pipeline::parse_sample_mode(a.sample_mode);
    o.record.farthest_point = !a.random_subset;
    o.seed = a.seed;
    o.shard_size = a.batch.shard_size;
    o.shard = pipeline::parse_shard_selection(a.batch.shard);
    o.resume = a.batch.resume;
    o.category = a.category;
    o.all_categories = a.all_categories;
    o.threads = global.threads;
    o.progress = a.batch.progress_mode(global.quiet);
    o.import = a.import.options();

    const pipeline::PreprocessSummary s = pipeline::run_preprocess(o);
    if (s.rank == 0) {
        if (a.json) {
            nlohmann::ordered_json j = {{"inputs", s.inputs},
                                        {"shards", s.shards},
                                        {"shards_done", s.shards_done},
                                        {"succeeded", s.succeeded},
                                        {"failed", s.failed},
                                        {"manifest_written", s.manifest_written},
                                        {"processed_now", s.batch.processed},
                                        {"seconds", s.batch.seconds},
                                        {"shapes_per_second", s.batch.items_per_second()},
                                        {"ranks", s.ranks}};
            std::cout << j.dump(2) << "\n";
        } else {
            fmt::print(
                "{}: {} of {} shapes written, {} failed{}; {}/{} shards; {:.2f} shapes/s{}\n",
                a.out, s.succeeded, s.inputs, s.failed, s.failed ? " (failures.jsonl)" : "",
                s.shards_done, s.shards, s.batch.items_per_second(),
                s.manifest_written ? "" : "; manifest pending (--resume once all shards are done)");
        }
    }
    if (s.inputs == 0)
        throw Error(ErrorKind::input, "preprocess: no model files found in the inputs");
    return batch_exit("preprocess " + a.out, s.failed, s.succeeded + s.failed, s.first_failure,
                      (std::filesystem::path(a.out) / "failures.jsonl").string(), a.import.strict);
}

PARTASM_COMMAND(
    "preprocess", "Turn multi-part models into sharded training data (HDF5 or DGL-Net .npy)", 40,
    [](CLI::App& app, const GlobalOptions& global) -> std::function<int()> {
        auto a = std::make_shared<PreprocessArgs>();
        app.add_option("INPUT", a->inputs,
                       "Model files, folders (recursive), partasm synth output, PartNet "
                       "annotation folders, or list files (.txt/.list)")
            ->required();
        app.add_option("--out-dir", a->out, "Dataset folder to write (created; required)");
        add_deprecated_alias(app, "--out", "--out-dir", a->out);
        app.add_option("-n,--points", a->points, "Points per part")
            ->capture_default_str()
            ->check(CLI::PositiveNumber);
        app.add_option("--max-parts", a->max_parts, "Skip shapes with more parts than this")
            ->capture_default_str()
            ->check(CLI::PositiveNumber);
        app.add_option("--format", a->format,
                       "Output: hdf5 shards, dgl (DGL-Net's layout: one pickled dict per shape), or npy (the same arrays, one plain .npy per field)")
            ->capture_default_str()
            ->check(CLI::IsMember({"hdf5", "dgl", "npy"}));
        app.add_option("--category", a->category,
                       "Category of every shape (overrides manifest/path)");
        app.add_flag("--all-categories", a->all_categories,
                     "Furniture libraries (.sh3f): keep the entries outside chair, table, sofa, "
                     "bed, storage "
                     "and lamp too");
        app.add_option("--seed", a->seed, "Seed of the sampling")->capture_default_str();
        app.add_option("--sample-mode", a->sample_mode, "Surface sampling: outer or all")
            ->capture_default_str()
            ->check(CLI::IsMember({"outer", "all"}));
        app.add_flag(
            "--random-subset", a->random_subset,
            "Uniform random points instead of farthest-point thinning (as DGL-Net's data)");
        add_batch_flags(app, a->batch, "", "Shapes");
        app.add_flag("--json", a->json, "Print the summary as JSON");
        add_import_flags(app, a->import);
        return [a, &global] { return run(*a, global); };
    });

}  // namespace
}  // namespace partasm::cli
