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

// Whether `--keep fraction` keeps the shape: the first 64 bits of the SHA-256 of its id, read as
// a number in [0, 1), fall below the fraction. A hash of its own (not the split's FNV bucket, which
// puts every train shape in [0, 0.7)), so that a kept fraction is drawn evenly from a split, and a
// smaller fraction keeps a subset of what a larger one keeps (nested learning-curve libraries).
bool kept(const std::string& shape_id, double fraction) {
    if (fraction >= 1.0) return true;
    const std::string hex = io::sha256_hex(shape_id).substr(0, 16);
    const double u = double(std::stoull(hex, nullptr, 16)) / 18446744073709551616.0;  // 2^64
    return u < fraction;
}

struct TemplatesArgs {
    std::vector<std::string> data;
    std::string split = "train";
    std::vector<double> keep;  ///< per --data, in order: the fraction of its shapes kept (1 each)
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
    if (a.keep.size() > a.data.size())
        throw Error(ErrorKind::usage, fmt::format("templates: --keep: {} values for {} --data",
                                                  a.keep.size(), a.data.size()));
    // Shapes are read and described one at a time: only descriptors and poses are kept.
    model::TemplateLibrary lib(a.points, a.options);
    nlohmann::json sources = nlohmann::json::array();
    for (std::size_t d = 0; d < a.data.size(); ++d) {
        const std::string& dir = a.data[d];
        const double keep = d < a.keep.size() ? a.keep[d] : 1.0;
        const io::DatasetReader reader(dir);
        std::vector<std::size_t> idx;
        if (a.split == "all")
            for (std::size_t i = 0; i < reader.size(); ++i) idx.push_back(i);
        else
            idx = reader.indices(a.split);
        std::size_t added = 0;
        for (std::size_t i : idx)
            if (kept(reader.manifest().shapes[i].id, keep)) {
                lib.add(reader.read(i));
                ++added;
            }
        nlohmann::json source = {
            {"path", dir},
            {"manifest_sha256",
             io::sha256_files({(std::filesystem::path(dir) / "manifest.json").string()})},
            {"split", a.split},
            {"shapes", added}};
        if (keep < 1.0) source["keep"] = keep;
        sources.push_back(std::move(source));
    }
    if (lib.templates().empty())
        throw Error(ErrorKind::usage,
                    fmt::format("templates: no shapes in the {} split of the data{}", a.split,
                                a.keep.empty() ? "" : " (after --keep)"));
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
        app.add_option(
               "--keep", a->keep,
               "Fraction of each --data's split kept as templates, in the order of --data "
               "(default 1 each), drawn by a hash of the shape id: a smaller fraction keeps "
               "a subset of a larger one (learning curves)")
            ->check(CLI::Range(0.0, 1.0));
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
        app.add_option("--orient", a->options.orient,
                       "A kit part's copied rotation is turned by the axis-aligned rotation that "
                       "lays its points best onto its template part's, when that leaves less than "
                       "ORIENT times the Chamfer distance of the unturned part (0: never turned)")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--shape-weight", a->options.shape_weight,
                       "The ten cheapest templates are ranked again by their cost plus this times "
                       "the Chamfer distances of the kit's parts to their template parts, each "
                       "part turned as well as it can be (0: the cheapest wins)")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--mirror", a->options.mirror,
                       "In-process assembly (--fixed): a part whose twin is placed takes the free "
                       "mirror slot of that twin nearest to the template's pose for it, a slot "
                       "free where no twin stands within MIRROR (normalized units; 0: never)")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--mirror-support", a->options.mirror_support,
                       "The share of the placed parts that must mirror onto placed parts of their "
                       "class across a plane for it to be a mirror plane")
            ->capture_default_str()
            ->check(CLI::Range(0.0, 1.0));
        app.add_option("--inprocess-cost-weight", a->options.inprocess_cost_weight,
                       "In-process assembly (--fixed) ranks templates by how they fit the fixed "
                       "parts (mean squared distance) plus this times their match cost per part "
                       "(0: the fit alone)")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--inprocess-float-gap", a->options.inprocess_float_gap,
                       "In-process assembly (--fixed): of the 5 best-ranked templates, those that "
                       "leave a part farther than this from every other part (normalized units) "
                       "go behind the others (0: the ranking as it is)")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--inprocess-neighbour-weight", a->options.inprocess_neighbour_weight,
                       "In-process assembly (--fixed) adds this times how far the fitted template "
                       "misplaces the fixed part each part to place stands nearest to (normalized "
                       "units, the mean over the parts to place) to its rank (0: not counted)")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--distinct-samples", a->options.distinct_samples,
                       "Several samples (assemble --samples K, eval's Min-of-K): of the 5 K "
                       "cheapest templates, one that places every part within this Chamfer "
                       "distance of where an earlier sample does adds nothing and goes behind "
                       "the others (the part accuracy's 0.01; 0: the K cheapest as ranked)")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--cover-categories-from", a->options.cover_categories_from,
                       "Several samples without --category: the samples from this one on are "
                       "first the nearest template of each category the samples before it do "
                       "not hold, then the rest (0: none brought in)")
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
