// partasm assemble KIT -o OUT: a kit of parts in arbitrary poses -> the assembled model, with an
// optional thumbnail and report; over many kits with --out-dir (docs/assembly.md).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/command.h"
#include "cli/default_model.h"
#include "cli/batch_flags.h"
#include "cli/refine_flags.h"
#include "cli/import_options.h"
#include "io/error.h"
#include "cli/torch_binary.h"
#ifdef PARTASM_WITH_TORCH
#include "model/train/model_pose_provider.h"
#else
#include "model/engine/engine_pose_provider.h"
#endif
#include "model/engine/predictor_pose_provider.h"
#include "model/engine/retrieval.h"
#include "pipeline/assembly/assembly.h"
#include "pipeline/assembly/batch_assembly.h"
#include "pipeline/batch/preprocess_inputs.h"

namespace partasm::cli {

namespace {

namespace fs = std::filesystem;

struct AssembleArgs {
    std::vector<std::string> kits;
    std::string output, out_dir, format = "glb";
    std::string model, poses;
    std::string device = "auto";
    std::string thumbnail, report, candidates_dir;
    bool thumbnails = false;
    bool json = false;
    int samples = 1;
    std::string select = "symmetry";
    std::uint64_t seed = 0;
    std::string fixed;
    std::string category;
    bool by_category = false;
    std::string placement = "floor";
    int thumbnail_size = 512;
    BatchFlags batch{.shard_size = 16};
    ImportFlags import;
    RefineFlags refine;
};

// What assemble refines without --refine / --no-refine / --refine-steps (docs/assembly.md
// "Refinement": chosen on the val splits). Poses given with --poses are used as they are unless
// a refinement is asked for.
constexpr const char* kDefaultRefineSteps = "snap,symmetry";

// The --select names, from the rule table (pipeline/assembly/score.h).
std::vector<std::string> selection_rule_names() {
    std::vector<std::string> names;
    for (pipeline::SelectionRule r : pipeline::all_selection_rules())
        names.emplace_back(pipeline::to_string(r));
    return names;
}

std::vector<std::string> split_names(const std::string& text) {
    std::vector<std::string> names;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) names.push_back(item);
    return names;
}

// The model a command runs, looked up once: its path, the name its report gives, and whether it
// is a template library. Empty with --poses.
struct ModelChoice {
    std::string path, name;
    bool library = false;
};

ModelChoice model_choice(const AssembleArgs& c) {
    if (!c.poses.empty()) return {};
    // The report names the model as given, or "default" for the bundled one (not its absolute
    // path, so reports are the same on every machine).
    ModelChoice m = c.model.empty() ? ModelChoice{resolve_default_model(), "default"}
                                    : ModelChoice{c.model, c.model};
    m.library = model::TemplateLibrary::is_library(m.path);
    return m;
}

std::shared_ptr<pipeline::PoseProvider> load_model_provider(const AssembleArgs& c,
                                                            const ModelChoice& m) {
    const auto& [path, name, library] = m;
    // A template library (partasm templates) runs alike in both executables (torch-free).
    if (library) {
        const auto predictor = model::RetrievalPredictor::load(path);
        predictor->check_category(c.category);  // before any kit is read
        model::PredictOptions base;
        base.category = c.category;
        return std::make_shared<model::PredictorPoseProvider>(predictor, name, base, false);
    }
    if (!c.category.empty() || c.by_category)
        throw Error(ErrorKind::usage,
                    fmt::format("assemble: {} needs a template library; {} is a network",
                                c.by_category ? "--by-category" : "--category", path));
#ifdef PARTASM_WITH_TORCH
    // partasm-torch: libtorch on any device (the reference path; docs/benchmarks.md compares).
    return std::make_shared<model::ModelPoseProvider>(path, name, c.device);
#else
    return std::make_shared<model::EnginePoseProvider>(path, name);
#endif
}

std::shared_ptr<pipeline::PoseProvider> provider_for(const AssembleArgs& c, const ModelChoice& m,
                                                     const pipeline::InputItem* item, bool batch) {
    if (!c.poses.empty()) {
        std::string path = c.poses;
        // In batch mode --poses is a folder with <id>.json per kit.
        if (batch) path = (fs::path(c.poses) / (item->id + ".json")).string();
        return std::make_shared<pipeline::KnownPoseProvider>(pipeline::load_known_poses(path));
    }
    return load_model_provider(c, m);
}

pipeline::AssembleOptions assemble_options(const AssembleArgs& c, const ModelChoice& m) {
    pipeline::AssembleOptions o;
    o.samples = c.samples;
    o.seed = c.seed;
    o.kit.seed = c.seed;
    o.fixed = split_names(c.fixed);
    o.placement = pipeline::parse_placement(c.placement);
    o.selection.rule = pipeline::parse_selection_rule(c.select);
    // Known poses and a template library's are used as they are (refining the library's poses
    // changes nothing measurable on the val splits: docs/assembly.md "Refinement").
    const bool network = c.poses.empty() && !m.library;
    o.refine = c.refine.options(network ? kDefaultRefineSteps : "none");
    return o;
}

int run_single(const AssembleArgs& c) {
    if (c.output.empty())
        throw Error(ErrorKind::usage,
                    "assemble: give -o OUT.(glb|gltf|obj), or --out-dir for batches");
    pipeline::AssembleJob job;
    job.kit = c.kits[0];
    job.import = c.import.options();
    job.output = c.output;
    job.thumbnail = c.thumbnail;
    job.report = c.report;
    job.candidates_dir = c.candidates_dir;
    const ModelChoice m = model_choice(c);
    job.options = assemble_options(c, m);
    job.thumbnail_options.width = job.thumbnail_options.height = c.thumbnail_size;
    const auto provider = provider_for(c, m, nullptr, false);
    const pipeline::AssemblyResult r =
        with_context(c.kits[0], [&] { return pipeline::run_assembly(job, *provider); });
    double total = 0;
    for (const auto& [stage, ms] : r.timings_ms) total += ms;
    const std::string like =
        r.source() ? fmt::format(", like template {}", r.source()->id) : std::string();
    spdlog::info(
        "assemble: wrote {} ({} parts, {}{}{}; {:.0f} ms)", c.output, r.assembled.parts.size(),
        r.model, like,
        r.scores.empty() ? "" : fmt::format(", sample {} of {}", r.selected, r.scores.size()),
        total);
    if (const io::TemplateSource* s = r.source(); s && s->unlike) {
        // What helps, measured on the real benchmark (docs/model-card.md "At a glance"): the
        // kit's category (15.5 -> 21.5 % per shape) and a look at the nearest designs.
        std::string hint;
        if (c.category.empty())
            hint += "; --category NAME (what the kit is) lets only templates of that kind compete";
        if (c.candidates_dir.empty())
            hint +=
                "; --samples 10 --candidates-dir DIR writes the 10 nearest templates' "
                "assemblies to choose from";
        spdlog::warn(
            "assemble: {} is unlike every template of the model (match cost {:.2f} per part, at "
            "or above its unlike_cost): the result is likely wrong (docs/model.md \"Template "
            "retrieval\"){}",
            c.kits[0], s->cost / double(std::max<std::size_t>(1, r.assembled.parts.size())), hint);
    }
    if (!c.candidates_dir.empty())
        spdlog::info("assemble: wrote {} candidate{} into {}", r.candidates.size(),
                     r.candidates.size() == 1 ? "" : "s", c.candidates_dir);
    return 0;
}

int run_batch(const AssembleArgs& c, const GlobalOptions& global) {
    if (!c.output.empty() || !c.thumbnail.empty() || !c.report.empty() || !c.candidates_dir.empty())
        throw Error(ErrorKind::usage,
                    "assemble --out-dir: -o, --thumbnail, --report and --candidates-dir are for "
                    "one kit; use --format and --thumbnails in batch mode");
    const std::vector<pipeline::InputItem> items = pipeline::discover_inputs(c.kits);
    spdlog::info("assemble: {} kit{} into {}{}", items.size(), items.size() == 1 ? "" : "s",
                 c.out_dir, c.batch.resume ? " (resuming)" : "");
    pipeline::AssembleBatchOptions o;
    o.out_dir = c.out_dir;
    o.format = c.format;
    o.thumbnails = c.thumbnails;
    o.import = c.import.options();
    const ModelChoice m = model_choice(c);
    o.assemble = assemble_options(c, m);
    o.by_category = c.by_category;
    o.thumbnail_options.width = o.thumbnail_options.height = c.thumbnail_size;
    c.batch.apply(o.batch, global.quiet);
    o.batch.threads = global.threads;
    // One model for every kit (loaded once); known poses are read per kit.
    std::shared_ptr<pipeline::PoseProvider> shared;
    if (c.poses.empty()) shared = provider_for(c, m, nullptr, true);
    const pipeline::AssemblyBatchSummary s = pipeline::run_assembly_batch(
        items,
        [&](const pipeline::InputItem& item) {
            return shared ? shared : provider_for(c, m, &item, true);
        },
        o);
    if (c.json)
        std::cout << nlohmann::ordered_json{{"out_dir", c.out_dir},
                                            {"kits", s.items},
                                            {"selected", s.selected_items},
                                            {"processed_now", s.processed},
                                            {"succeeded", s.succeeded},
                                            {"failed", s.failed},
                                            {"unlike", s.unlike},
                                            {"shards", s.shards},
                                            {"shards_written", s.shards_written},
                                            {"shards_skipped", s.shards_skipped},
                                            {"seconds", s.seconds},
                                            {"kits_per_second", s.items_per_second()}}
                         .dump(2)
                  << "\n";
    else
        fmt::print(
            "assemble: {} of {} kits assembled, {} failed{}{}; {}/{} shards ({} skipped); {:.2f} "
            "kits/s\n",
            s.succeeded, s.selected_items, s.failed, s.failed ? " (failures.jsonl)" : "",
            m.library ? fmt::format(", {} unlike every template (likely wrong)", s.unlike) : "",
            s.shards_written + s.shards_skipped, s.shards, s.shards_skipped, s.items_per_second());
    // Failed kits are recorded in failures.jsonl (docs/cli.md, "Batches").
    return batch_exit("assemble " + c.out_dir, s.failed, s.processed, s.first_failure,
                      (fs::path(c.out_dir) / "failures.jsonl").string(), c.import.strict);
}

}  // namespace

PARTASM_COMMAND(
    "assemble",
    "Assemble a kit of parts in arbitrary poses into a model (GLB/glTF/OBJ), or many with "
    "--out-dir",
    50, [](CLI::App& app, const GlobalOptions& global) -> std::function<int()> {
        auto c = std::make_shared<AssembleArgs>();
        app.add_option(
               "kits", c->kits,
               "Kit: a model file or folder of part files; with --out-dir also folders of kits, "
               "list files (.txt) and manifests")
            ->required();
        app.add_option("-o,--output", c->output, "Assembled model (.glb, .gltf or .obj)");
        app.add_option(
            "--model", c->model,
            "Model folder: a network (model.json + model.safetensors) or a template library "
            "(partasm templates); default: the bundled library (share/partasm/models/default "
            "beside the executable, or $PARTASM_DEFAULT_MODEL)");
        app.add_option(
            "--poses", c->poses,
            "Known poses instead of a model: an assembly report or a scramble report (batch: a "
            "folder of <id>.json)");
        app.add_option("--device", c->device,
                       "Inference device: cpu, cuda or auto (the best this executable has: "
                       "partasm's CPU engine; in partasm-torch CUDA when a GPU is present). cuda "
                       "runs the command in partasm-torch")
            ->capture_default_str()
            ->check(CLI::IsMember({"cpu", "cuda", "auto"}));
        app.add_option("--thumbnail", c->thumbnail, "Write a PNG thumbnail of the assembled model");
        app.add_option("--report", c->report,
                       "Write the partasm.assembly/1 JSON report ('-': standard output)");
        app.add_option(
            "--candidates-dir", c->candidates_dir,
            "Also write every candidate of --samples, unrefined, as DIR/candidate-<k>.<ext of -o> "
            "(k as in the report's selection; with the template library the k-th nearest "
            "template that assembles the kit otherwise than those before it): alternatives to "
            "look at when the kit is unlike every template");
        app.add_option("--samples", c->samples,
                       "Candidate assemblies (the first with zero noise); one is kept by --select "
                       "(docs/assembly.md: measured no more accurate than 1)")
            ->capture_default_str()
            ->check(CLI::Range(1, 1000));
        app.add_option(
               "--select", c->select,
               "Rule keeping one of --samples candidates: symmetry (the zero-noise one unless "
               "another "
               "is clearly more mirror-symmetric), defects (fewest interpenetrating and floating "
               "parts), contacts (defects, then most contacts), consensus (most agreement with the "
               "other candidates)")
            ->capture_default_str()
            ->check(CLI::IsMember(selection_rule_names()));
        app.add_option("--seed", c->seed, "Seed of sampling and noise")->capture_default_str();
        app.add_option(
            "--fixed", c->fixed,
            "Comma-separated parts that stay where they are in the kit (a template library, or a "
            "network with an in-process decoder)");
        app.add_option("--category", c->category,
                       "What the kit is (a template library: only its templates of this category "
                       "compete; the bundled one has bed, chair, lamp, sofa, storage, table)");
        app.add_flag("--by-category", c->by_category,
                     "Batch: each kit as if given --category of its own (a list file's category "
                     "column, a manifest's, or its folder's name), where the library holds it; "
                     "otherwise every template");
        app.add_option(
               "--placement", c->placement,
               "floor (bounding-box bottom centre at the origin) or centre (normalized origin)")
            ->capture_default_str()
            ->check(CLI::IsMember({"floor", "centre", "center"}));
        app.add_option("--thumbnail-size", c->thumbnail_size,
                       "Thumbnail width and height in pixels")
            ->capture_default_str()
            ->check(CLI::Range(16, 4096));
        app.add_option("--out-dir", c->out_dir,
                       "Batch: assemble every kit into this folder (<id>.<format>, <id>.json)");
        app.add_option("--format", c->format, "Batch: output format")
            ->capture_default_str()
            ->check(CLI::IsMember({"glb", "gltf", "obj"}));
        app.add_flag("--thumbnails", c->thumbnails, "Batch: also write <id>.png");
        app.add_flag("--json", c->json,
                     "Print the summary as JSON on standard output (batch: the counts; one "
                     "kit: its assembly report, as --report -)");
        add_batch_flags(app, c->batch, "Batch: ", "kits");
        add_import_flags(app, c->import);
        add_refine_flags(app, c->refine,
                         std::string(kDefaultRefineSteps) +
                             " with a network; none with a template library or --poses");
        return [c, &global] {
#ifndef PARTASM_WITH_TORCH
            // partasm: the torch-free engine on the CPU (its "auto"); cuda needs libtorch, before
            // anything else is looked at.
            if (c->device == "cuda" && c->poses.empty()) exec_torch_binary();
#endif
            if (!c->model.empty() && !c->poses.empty())
                throw Error(ErrorKind::usage, "assemble: give --model or --poses, not both");
            if ((!c->category.empty() || c->by_category) && !c->poses.empty())
                throw Error(ErrorKind::usage,
                            "assemble: --category and --by-category choose templates; not with "
                            "--poses");
            if (!c->category.empty() && c->by_category)
                throw Error(ErrorKind::usage,
                            "assemble: give --category or --by-category, not both");
            if (c->by_category && c->out_dir.empty())
                throw Error(ErrorKind::usage,
                            "assemble: --by-category takes each kit's category in batch mode "
                            "(--out-dir); for one kit give --category NAME");
            if (!c->out_dir.empty()) return run_batch(*c, global);
            if (c->kits.size() != 1)
                throw Error(ErrorKind::usage, "assemble: several kits need --out-dir");
            if (c->json) {
                if (!c->report.empty() && c->report != "-")
                    throw Error(ErrorKind::usage,
                                "assemble: --json prints the report; give it or --report FILE");
                c->report = "-";
            }
            return run_single(*c);
        };
    });

}  // namespace partasm::cli
