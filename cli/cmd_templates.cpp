// partasm templates --data DATASET -o DIR: a template library (model/engine/template_library.h) of a
// dataset split's assembled shapes, usable wherever a model is (--model DIR of assemble and eval).
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cli/command.h"
#include "io/dataset.h"
#include "io/error.h"
#include "io/sha256.h"
#include "model/engine/template_library.h"

namespace partasm::cli {
namespace {

struct TemplatesArgs {
    std::vector<std::string> data;
    std::string split = "train";
    std::string out;
    int points = 256;
    model::RetrievalOptions options;
};

int run_templates(const TemplatesArgs& a) {
    // The library file refuses an empty name (retrieval_options_from_json): refuse it here too,
    // before anything is read or written.
    for (const std::string& c : a.options.request_only)
        if (c.empty())
            throw Error(ErrorKind::usage, "templates: --request-only needs a category name");
    if (std::isfinite(a.options.request_only_cost) && a.options.request_only.empty())
        throw Error(ErrorKind::usage,
                    "templates: --request-only-cost is what request-only templates pay; name "
                    "their category with --request-only");
    // Shapes are read and described one at a time: only descriptors and poses are kept.
    model::TemplateLibrary lib(a.points, a.options);
    nlohmann::json sources = nlohmann::json::array();
    for (const std::string& dir : a.data) {
        const io::DatasetReader reader(dir);
        std::vector<std::size_t> idx;
        if (a.split == "all")
            for (std::size_t i = 0; i < reader.size(); ++i) idx.push_back(i);
        else
            idx = reader.indices(a.split);
        for (std::size_t i : idx) lib.add(reader.read(i));
        sources.push_back(
            {{"path", dir},
             {"manifest_sha256",
              io::sha256_files({(std::filesystem::path(dir) / "manifest.json").string()})},
             {"split", a.split},
             {"shapes", idx.size()}});
    }
    if (lib.templates().empty())
        throw Error(ErrorKind::usage,
                    fmt::format("templates: no shapes in the {} split of the data", a.split));
    // A library of which no template competes for a kit of no category could assemble nothing
    // without --category.
    const std::vector<std::string> cats = lib.categories();
    if (!std::isfinite(a.options.request_only_cost) &&
        std::all_of(cats.begin(), cats.end(),
                    [&](const std::string& c) { return lib.request_only(c); }))
        throw Error(ErrorKind::usage,
                    fmt::format("templates: --request-only names every category of the data ({}): "
                                "a kit of no category would have no template",
                                fmt::join(cats, ", ")));
    lib.save(a.out, {{"sources", sources}, {"shapes", lib.templates().size()}});
    spdlog::info("templates: wrote {} ({} templates, {} parts)", a.out, lib.templates().size(),
                 lib.part_count());
    return 0;
}

PARTASM_COMMAND(
    "templates",
    "Collect a template library from a dataset's assembled shapes (retrieval: --model DIR)", 58,
    [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
        auto a = std::make_shared<TemplatesArgs>();
        app.add_option("--data", a->data,
                       "Preprocessed dataset folder (partasm preprocess); repeat it for several")
            ->required();
        app.add_option("--data-split", a->split, "Split whose shapes become templates")
            ->capture_default_str()
            ->check(CLI::IsMember({"train", "val", "test", "all"}));
        app.add_option("-o,--out-dir", a->out, "Library folder: model.json + templates.safetensors")
            ->required();
        app.add_option("--points", a->points, "Points per part the descriptors are computed from")
            ->capture_default_str()
            ->check(CLI::Range(1, model::kMaxTemplatePoints));
        app.add_option("--spread-weight", a->options.spread_weight,
                       "Matching: weight of the spread difference beside the extent difference")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--class-weight", a->options.class_weight,
                       "Matching: cost of pairing parts whose equivalence classes differ in size")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--unmatched-weight", a->options.unmatched_weight,
                       "Matching: cost of a part without a partner, per unit of its extents")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--scale-weight", a->options.scale_weight,
                       "Matching: cost per kit part and unit of |ln(size ratio)| of a template of "
                       "another real size (the shapes' scale in metres; ratios past 8 cost the "
                       "same; 0: sizes not compared)")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--offset-weight", a->options.offset_weight,
                       "Matching: weight of the difference in how far each part's centroid lies "
                       "off its box centre (a tapered or one-sided part from a symmetric one)")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--stretch", a->options.stretch,
                       "Lent positions follow the kit's part sizes: stretched along each object "
                       "axis by f^STRETCH, f the kit's paired part extents over the template's "
                       "(0: positions as the template holds them)")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--unlike-cost", a->options.unlike_cost,
                       "Match cost per kit part from which a kit counts as unlike every template "
                       "(assemble warns, reports say \"unlike\")")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--request-only", a->options.request_only,
                       "Category whose templates compete only for a kit of that category "
                       "(assemble --category, eval --by-category); repeatable, e.g. other");
        app.add_option("--request-only-cost", a->options.request_only_cost,
                       "Let --request-only templates compete for a kit of no category too, at "
                       "this much more match cost per kit part (the bundled library: 0.3); "
                       "default: never")
            ->check(CLI::NonNegativeNumber);
        return [a] { return run_templates(*a); };
    });

}  // namespace
}  // namespace partasm::cli
