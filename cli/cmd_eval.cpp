// partasm eval --model M --data DATASET: metrics of a trained model on a dataset split, with a
// JSON + Markdown + HTML report (docs/evaluation.md).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli/command.h"
#include "cli/option_alias.h"
#include "cli/torch_binary.h"
#include "cli/default_model.h"
#include "cli/refine_flags.h"
#include "io/error.h"
#include "model/train/evaluate.h"

namespace partasm::cli {

namespace {

int run_eval(const model::EvalOptions& given, bool json) {
    model::EvalOptions o = given;
    if (o.model.empty()) o.model = resolve_default_model();
    const pipeline::EvalReport r = model::evaluate(o);
    std::fputs((json ? pipeline::eval_report_json(r) : pipeline::eval_report_markdown(r)).c_str(),
               stdout);
    if (!o.report_dir.empty()) spdlog::info("eval: wrote {}/report.{{json,md,html}}", o.report_dir);
    return 0;
}

}  // namespace

PARTASM_COMMAND(
    "eval", kEvalSummary, kEvalOrder,
    [](CLI::App& app, const GlobalOptions& global) -> std::function<int()> {
        auto o = std::make_shared<model::EvalOptions>();
        auto json = std::make_shared<bool>(false);
        auto progress = std::make_shared<std::string>("auto");
        auto no_inprocess = std::make_shared<bool>(false);
        auto refine = std::make_shared<RefineFlags>();
        app.add_option("--model", o->model,
                       "Run folder or model.json of a network or a template library (default: the "
                       "bundled library); with --ablation a folder of runs");
        app.add_option("--data", o->data, "Preprocessed dataset folder (manifest.json)")
            ->required();
        app.add_option("--data-split", o->split,
                       "Split to evaluate (all: every shape, e.g. a data set of real models)")
            ->capture_default_str()
            ->check(CLI::IsMember({"train", "val", "test", "all"}));
        // The spelling of earlier releases; --split is the import policy everywhere else.
        add_deprecated_alias(app, "--split", "--data-split", o->split);
        app.add_option("--samples", o->samples, "Noise samples per shape (sample 0 has zero noise)")
            ->capture_default_str()
            ->check(CLI::Range(1, 1000));
        app.add_option("--seed", o->seed, "Noise seed")->capture_default_str();
        app.add_option("--report-dir", o->report_dir,
                       "Write report.json, report.md, report.html and thumbs/ here");
        add_deprecated_alias(app, "--report", "--report-dir", o->report_dir);
        app.add_option("--candidates", o->candidates_file,
                       "Write JSONL: per shape, every sample's metrics and selection scores (study "
                       "of --samples rules)");
        app.add_option("--shuffle-parts", o->shuffle_parts,
                       "Put every shape's parts in a random order first (this seed), as kits come "
                       "in any order")
            ->check(CLI::NonNegativeNumber);
        app.add_flag("--ablation", o->ablation,
                     "Evaluate every run folder inside --model and tabulate them");
        app.add_flag("--no-inprocess", *no_inprocess,
                     "Skip the in-process metrics of models with a decoder");
        app.add_option("--gallery", o->gallery,
                       "Best and worst shapes shown with thumbnails in the report")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--max-shapes", o->max_shapes, "Evaluate at most this many shapes; 0 = all")
            ->capture_default_str();
        app.add_option("--device", o->device, "cpu, cuda or auto (CUDA when a GPU is present)")
            ->capture_default_str()
            ->check(CLI::IsMember({"cpu", "cuda", "auto"}));
        app.add_option("--batch-size", o->batch_size, "Shapes per forward pass")
            ->capture_default_str()
            ->check(CLI::PositiveNumber);
        app.add_flag("--json", *json, "Print the report as JSON instead of Markdown");
        app.add_option("--progress", *progress,
                       "Shapes evaluated on stderr: auto (bar on a TTY, lines otherwise), bar, "
                       "lines, none (-q: none)")
            ->capture_default_str()
            ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
        app.add_flag("--by-category", o->by_category,
                     "A template library matches each shape only against templates of its own "
                     "category (the paper's per-category protocol; a category it lacks: all)");
        app.add_flag("--leave-one-out", o->leave_one_out,
                     "A template library evaluated on shapes it was made of: each shape's own "
                     "template does not compete (it copies the nearest other design)");
        add_refine_flags(app, *refine, "none");
        return [o, json, no_inprocess, refine, progress, &global] {
            o->progress = global.quiet && *progress == "auto"
                              ? pipeline::ProgressMode::none
                              : pipeline::parse_progress_mode(*progress);
            if (o->split != "train" && o->split != "val" && o->split != "test" && o->split != "all")
                throw Error(ErrorKind::usage, "eval: --data-split must be train, val, test or all");
            o->inprocess = !*no_inprocess;
            o->refine = refine->options("none");
            return run_eval(*o, *json);
        };
    });

}  // namespace partasm::cli
