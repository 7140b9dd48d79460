// `partasm synth`: seeded shapes of every category, validated and written with their truth.
#include "pipeline/synth/synth.h"

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/export.h"
#include "pipeline/synth/shape_builder.h"
#include "pipeline/synth/validate.h"

namespace partasm::pipeline::synth {

const char* generator_version() { return "partasm-synth 1.8"; }

const char* to_string(Category c) {
    switch (c) {
        case Category::chair: return "chair";
        case Category::table: return "table";
        case Category::lamp: return "lamp";
        case Category::storage: return "storage";
        case Category::bed: return "bed";
        case Category::sofa: return "sofa";
    }
    return "chair";
}

Category category_from_string(const std::string& name) {
    for (Category c : all_categories())
        if (name == to_string(c)) return c;
    throw Error(ErrorKind::usage,
                "unknown category '" + name + "' (chair, table, lamp, storage, bed, sofa)");
}

const std::vector<Category>& all_categories() {
    static const std::vector<Category> all{Category::chair, Category::table, Category::lamp,
                                           Category::storage, Category::bed, Category::sofa};
    return all;
}

const std::vector<VariantAxis>& variant_axes(Category c) {
    static const std::vector<VariantAxis> chair{
        {"base", {"four_leg", "swivel", "sled", "cantilever"}},
        {"leg", {"none", "square", "tapered_square", "round", "tapered_round"}},
        {"stretcher", {"none", "h", "box", "ring", "crossbar"}},
        {"back", {"solid", "slat", "ladder", "spindle", "none"}},
        {"size", {"dining", "lounge", "bar"}},
        {"arms", {"none", "arms"}},
        {"cushion", {"none", "cushion"}},
        {"back_shape", {"none", "flat", "curved"}},
        {"arm_shape", {"none", "flat", "curved"}}};
    static const std::vector<VariantAxis> table{{"base", {"four_leg", "trestle", "pedestal"}},
                                                {"top", {"rect", "round"}},
                                                {"apron", {"none", "apron"}},
                                                {"shelf", {"none", "shelf"}},
                                                {"drawers", {"none", "one", "two"}},
                                                {"pedestal_base", {"none", "disc", "feet"}}};
    static const std::vector<VariantAxis> lamp{{"type", {"floor", "desk", "hanging"}},
                                               {"shade", {"cone", "cylinder", "dome"}},
                                               {"base", {"none", "disc", "box"}},
                                               {"suspension", {"none", "chain", "cord"}}};
    static const std::vector<VariantAxis> storage{
        {"type",
         {"bookcase", "cabinet", "drawer_unit", "sideboard", "chest", "wardrobe", "tv_unit", "box",
          "nightstand"}},
        {"top", {"none", "inset", "overlay"}},
        {"base", {"none", "plinth", "legs"}},
        {"doors", {"none", "one", "two"}},
        {"handle", {"none", "knob", "bar"}},
        {"open_back", {"none", "open_back"}},
        {"tv_fronts", {"none", "doors", "drawers"}},
        {"grips", {"none", "handles", "hand_holes"}},
        {"drawer_build", {"none", "fronts", "panels"}}};
    static const std::vector<VariantAxis> bed{
        {"type", {"bed", "bench"}},           {"headboard", {"none", "panel", "slatted"}},
        {"footboard", {"none", "footboard"}}, {"legs", {"none", "four_legs", "panel"}},
        {"backrest", {"none", "backrest"}},   {"pillow", {"none", "pillow", "bolster"}}};
    static const std::vector<VariantAxis> sofa{{"type", {"armchair", "loveseat", "sofa"}},
                                               {"arms", {"none", "box", "rounded"}},
                                               {"legs", {"none", "round", "square", "tapered"}},
                                               {"back_cushions", {"none", "cushions"}},
                                               {"pillows", {"none", "pillows"}}};
    switch (c) {
        case Category::chair: return chair;
        case Category::table: return table;
        case Category::lamp: return lamp;
        case Category::storage: return storage;
        case Category::bed: return bed;
        case Category::sofa: return sofa;
    }
    return chair;
}

SynthShape generate_shape(Category category, std::uint64_t seed, int index) {
    const std::uint64_t base = mix_seed(mix_seed(seed, static_cast<std::uint64_t>(category) + 1),
                                        static_cast<std::uint64_t>(index));
    // The generators budget their part counts and keep parts that are not copies apart in
    // size; a draw that still breaks the documented guarantees (2..20 parts; copy groups equal
    // the extent-equivalence classes) is re-drawn with the next attempt's stream.
    for (int attempt = 0;; ++attempt) {
        Rng rng(mix_seed(base, static_cast<std::uint64_t>(attempt)));
        SynthShape s;
        switch (category) {
            case Category::chair: s = generate_chair(rng, index); break;
            case Category::table: s = generate_table(rng, index); break;
            case Category::lamp: s = generate_lamp(rng, index); break;
            case Category::storage: s = generate_storage(rng, index); break;
            case Category::bed: s = generate_bed(rng, index); break;
            case Category::sofa: s = generate_sofa(rng, index); break;
        }
        s.redraws = attempt;
        const std::size_t n = s.scene.parts.size();
        const bool ok =
            n >= 2 && n <= 20 && copy_groups_match_extents(s, kGeneratorEquivalenceThreshold);
        PARTASM_ASSERT(ok || attempt < 4095, "synth: no valid draw after 4096 attempts");
        if (ok) return s;
    }
}

namespace {

using nlohmann::ordered_json;

ordered_json hierarchy_json(const SynthShape& s) {
    // Builds the tree from the '/'-separated semantic paths; leaves list their part names.
    ordered_json root;
    struct Node {
        std::string name;
        std::vector<Node> children;
        std::vector<std::string> parts;
    };
    Node top;
    for (std::size_t i = 0; i < s.semantic_path.size(); ++i) {
        std::vector<std::string> names;
        std::stringstream ss(s.semantic_path[i]);
        for (std::string item; std::getline(ss, item, '/');) names.push_back(item);
        if (names.empty()) continue;
        if (top.name.empty()) top.name = names[0];
        Node* n = &top;
        for (std::size_t k = 1; k < names.size(); ++k) {
            Node* next = nullptr;
            for (Node& c : n->children)
                if (c.name == names[k]) next = &c;
            if (!next) {
                n->children.push_back({names[k], {}, {}});
                next = &n->children.back();
            }
            n = next;
        }
        n->parts.push_back(s.scene.parts[i].name);
    }
    std::function<ordered_json(const Node&)> to_json = [&](const Node& n) {
        ordered_json j;
        j["name"] = n.name;
        if (!n.parts.empty()) j["parts"] = n.parts;
        if (!n.children.empty()) {
            j["children"] = ordered_json::array();
            for (const Node& c : n.children) j["children"].push_back(to_json(c));
        }
        return j;
    };
    return to_json(top);
}

ordered_json entry_json(const SynthShape& s) {
    ordered_json j;
    j["id"] = s.id;
    j["file"] = s.id + ".glb";
    j["category"] = to_string(s.category);
    j["variant"] = s.variant;
    ordered_json f = ordered_json::object();
    for (const auto& [k, v] : s.features) f[k] = v;
    j["features"] = f;
    ordered_json parts = ordered_json::array(), labels = ordered_json::array();
    for (const io::Part& p : s.scene.parts) {
        parts.push_back(p.name);
        labels.push_back(p.label);
    }
    j["parts"] = parts;
    j["labels"] = labels;
    j["copy_group"] = s.copy_group;
    std::map<int, std::vector<std::string>> groups;
    for (std::size_t i = 0; i < s.copy_group.size(); ++i)
        groups[s.copy_group[i]].push_back(s.scene.parts[i].name);
    ordered_json cg = ordered_json::array();
    for (const auto& [g, names] : groups)
        if (names.size() >= 2) cg.push_back(names);
    j["copy_groups"] = cg;
    j["hierarchy"] = hierarchy_json(s);
    ordered_json contacts = ordered_json::array();
    for (const auto& [a, b] : s.contacts)
        contacts.push_back({s.scene.parts[static_cast<std::size_t>(a)].name,
                            s.scene.parts[static_cast<std::size_t>(b)].name});
    j["contacts"] = contacts;
    j["triangles"] = s.scene.triangle_count();
    return j;
}

struct Summary {
    Category category = Category::chair;
    int parts = 0;
    std::size_t triangles = 0;
    std::vector<int> group_sizes;  // sizes of groups >= 2
    int parts_in_groups = 0;
    std::vector<std::pair<std::string, std::string>> features;
    std::string variant;
    int redraws = 0;
};

Summary summarise(const SynthShape& s) {
    Summary m;
    m.category = s.category;
    m.parts = static_cast<int>(s.scene.parts.size());
    m.triangles = s.scene.triangle_count();
    std::map<int, int> sizes;
    for (int g : s.copy_group) ++sizes[g];
    for (const auto& [g, n] : sizes)
        if (n >= 2) {
            m.group_sizes.push_back(n);
            m.parts_in_groups += n;
        }
    m.features = s.features;
    m.variant = s.variant;
    m.redraws = s.redraws;
    return m;
}

}  // namespace

std::string manifest_entry_json(const SynthShape& shape) { return entry_json(shape).dump(); }

SynthStats generate_dataset(const SynthOptions& options) {
    if (options.count < 0) throw Error(ErrorKind::usage, "synth: --count must be >= 0");
    const std::vector<Category> cats =
        options.categories.empty() ? all_categories() : options.categories;
    const bool write = !options.out_dir.empty();
    if (write) {
        std::error_code ec;
        std::filesystem::create_directories(options.out_dir, ec);
        if (ec)
            throw Error(ErrorKind::output,
                        options.out_dir + ": cannot create folder: " + ec.message());
    }
    const auto start = std::chrono::steady_clock::now();
    const std::size_t total = cats.size() * static_cast<std::size_t>(options.count);
    std::vector<Summary> summaries(total);
    std::vector<std::string> entries(total);
    std::vector<std::string> errors(total);

    io::ExportOptions eo;
    eo.generator = generator_version();
    auto work = [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const Category c = cats[i / static_cast<std::size_t>(options.count)];
            const int index = static_cast<int>(i % static_cast<std::size_t>(options.count));
            try {
                const SynthShape s = generate_shape(c, options.seed, index);
                summaries[i] = summarise(s);
                if (write) {
                    entries[i] = entry_json(s).dump();
                    io::export_scene(
                        s.scene,
                        (std::filesystem::path(options.out_dir) / (s.id + ".glb")).string(), eo);
                }
            } catch (const Error& e) {
                errors[i] = e.what();
            }
        }
    };
    if (options.threads > 0) {
        tbb::task_arena arena(options.threads);
        arena.execute(
            [&] { tbb::parallel_for(tbb::blocked_range<std::size_t>(0, total, 8), work); });
    } else {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, total, 8), work);
    }
    for (const std::string& e : errors)
        if (!e.empty()) throw Error(ErrorKind::output, "synth: " + e);

    if (write) {
        // Assembled by hand from the per-shape entries so that the file is written in index
        // order and in one piece.
        std::string manifest = "{\"generator\":" + ordered_json(generator_version()).dump() +
                               ",\"seed\":" + std::to_string(options.seed) +
                               ",\"count_per_category\":" + std::to_string(options.count) +
                               ",\"frame\":{\"up\":\"+Y\",\"front\":\"+Z\",\"unit\":\"m\",\"floor_"
                               "y\":0},\"shapes\":[\n";
        for (std::size_t i = 0; i < total; ++i) {
            manifest += entries[i];
            manifest += i + 1 < total ? ",\n" : "\n";
        }
        manifest += "]}\n";
        io::write_file_atomic((std::filesystem::path(options.out_dir) / "manifest.json").string(),
                              manifest);
    }

    SynthStats st;
    st.shapes = static_cast<int>(total);
    std::map<std::string, std::set<std::string>> variants;
    std::map<std::string, double> tri_sum, part_sum, grouped, redraws;
    for (const Summary& m : summaries) {
        const std::string name = to_string(m.category);
        auto& pc = st.categories[name];
        if (pc.shapes == 0) {
            pc.min_parts = m.parts, pc.max_parts = m.parts;
            for (const VariantAxis& a : variant_axes(m.category))
                for (const std::string& v : a.values) pc.variant_coverage[a.name][v] = 0;
        }
        ++pc.shapes;
        ++pc.part_count_histogram[m.parts];
        for (int g : m.group_sizes) ++pc.group_size_histogram[g];
        for (const auto& [axis, value] : m.features) ++pc.variant_coverage[axis][value];
        pc.min_parts = std::min(pc.min_parts, m.parts);
        pc.max_parts = std::max(pc.max_parts, m.parts);
        tri_sum[name] += static_cast<double>(m.triangles);
        part_sum[name] += m.parts;
        grouped[name] += m.parts_in_groups;
        redraws[name] += m.redraws;
        variants[name].insert(m.variant);
    }
    for (auto& [name, pc] : st.categories) {
        pc.mean_parts = part_sum[name] / pc.shapes;
        pc.mean_triangles = tri_sum[name] / pc.shapes;
        pc.mean_redraws = redraws[name] / pc.shapes;
        pc.parts_in_copy_groups = part_sum[name] > 0 ? grouped[name] / part_sum[name] : 0.0;
        pc.distinct_variants = static_cast<int>(variants[name].size());
    }
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return st;
}

std::string format_stats_text(const SynthStats& stats) {
    std::ostringstream o;
    o << "shapes: " << stats.shapes << "  (" << stats.seconds << " s, "
      << (stats.seconds > 0 ? stats.shapes / stats.seconds : 0.0) << " shapes/s)\n";
    for (const auto& [name, pc] : stats.categories) {
        o << "\n== " << name << ": " << pc.shapes << " shapes, parts min " << pc.min_parts
          << " mean " << pc.mean_parts << " max " << pc.max_parts << ", triangles/shape "
          << pc.mean_triangles << ", parts with a copy " << 100.0 * pc.parts_in_copy_groups
          << "%, distinct variants " << pc.distinct_variants << ", re-draws/shape "
          << pc.mean_redraws << "\n";
        o << "part count histogram:\n";
        for (const auto& [n, c] : pc.part_count_histogram)
            o << "  " << (n < 10 ? " " : "") << n << ": " << c << "\n";
        o << "copy-group sizes (groups):";
        for (const auto& [n, c] : pc.group_size_histogram) o << "  " << n << ":" << c;
        o << "\nvariant coverage:\n";
        for (const auto& [axis, values] : pc.variant_coverage) {
            o << "  " << axis << ":";
            for (const auto& [v, c] : values) o << "  " << v << "=" << c;
            o << "\n";
        }
    }
    return o.str();
}

std::string format_stats_json(const SynthStats& stats) {
    ordered_json j;
    j["generator"] = generator_version();
    j["shapes"] = stats.shapes;
    j["seconds"] = stats.seconds;
    j["categories"] = ordered_json::object();
    for (const auto& [name, pc] : stats.categories) {
        ordered_json c;
        c["shapes"] = pc.shapes;
        c["min_parts"] = pc.min_parts;
        c["mean_parts"] = pc.mean_parts;
        c["max_parts"] = pc.max_parts;
        c["mean_triangles"] = pc.mean_triangles;
        c["parts_in_copy_groups"] = pc.parts_in_copy_groups;
        c["distinct_variants"] = pc.distinct_variants;
        c["mean_redraws"] = pc.mean_redraws;
        ordered_json h = ordered_json::object();
        for (const auto& [n, k] : pc.part_count_histogram) h[std::to_string(n)] = k;
        c["part_count_histogram"] = h;
        ordered_json g = ordered_json::object();
        for (const auto& [n, k] : pc.group_size_histogram) g[std::to_string(n)] = k;
        c["group_size_histogram"] = g;
        ordered_json v = ordered_json::object();
        for (const auto& [axis, values] : pc.variant_coverage) {
            ordered_json a = ordered_json::object();
            for (const auto& [val, k] : values) a[val] = k;
            v[axis] = a;
        }
        c["variant_coverage"] = v;
        j["categories"][name] = c;
    }
    return j.dump(2);
}

}  // namespace partasm::pipeline::synth
