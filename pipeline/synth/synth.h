// partasm synth: a procedural generator of PartNet-like, finest-grained multi-part furniture
// with ground truth (semantic labels and hierarchy, copy groups, contacts).
//
// Frame of every shape: metres, +Y up, front facing +Z, floor at y = 0 (the lowest vertex),
// Scene::unit_scale = 1. Parts are named `<label>_<k>` (k counts parts of one label from 0),
// Part::label is the semantic label. Each part's mesh is closed, outward oriented and centred
// on its own bounding-box centre (the part's local frame); Part::transform places it. Parts of
// one copy group share one mesh exactly (same vertex and index arrays), only the transforms
// differ (rotations and translations, never reflections). Shapes have 2 to 20 parts.
//
// Determinism: a shape depends only on (category, seed, index) and the generator version;
// generate_dataset gives byte-identical files for the same options on any thread count.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "io/scene.h"

namespace partasm::pipeline::synth {

/// Version written to manifest.json ("generator"); bumped whenever output for a seed changes.
const char* generator_version();

enum class Category { chair, table, lamp, storage, bed, sofa };

const char* to_string(Category c);
/// "chair" | "table" | "lamp" | "storage" | "bed" | "sofa"; throws Error(usage) otherwise.
Category category_from_string(const std::string& name);
/// All categories, in the order above.
const std::vector<Category>& all_categories();

/// One axis of structural variation of a category (e.g. chair "base": four_leg, swivel, ...).
struct VariantAxis {
    std::string name;
    std::vector<std::string> values;
};

/// The variant axes of a category; every value appears in a large enough data set.
const std::vector<VariantAxis>& variant_axes(Category c);

/// A generated shape with its ground truth. All per-part vectors are indexed like scene.parts.
struct SynthShape {
    io::Scene scene;
    Category category = Category::chair;
    int index = 0;
    std::string id;       ///< "<category>_<index, 6 digits>"
    std::string variant;  ///< the feature values joined by '/', e.g. "four_leg/h/slat/arms/none"
    /// (axis, value) pairs in the order of variant_axes(category); axes that do not apply to
    /// this shape (a stretcher axis on a swivel chair) are given as "none".
    std::vector<std::pair<std::string, std::string>> features;
    /// Copy group per part: parts with equal ids are exact copies of one mesh; ids are dense,
    /// 0.., in order of first appearance; a part without copies has a group of its own.
    std::vector<int> copy_group;
    /// Semantic path per part from the root, '/'-separated, ending in the label:
    /// "chair/chair_base/leg". Together they form the semantic hierarchy.
    std::vector<std::string> semantic_path;
    /// Pairs of part indices (i < j) that connect (touch) in the assembled pose.
    std::vector<std::pair<int, int>> contacts;
    /// How many draws were rejected before this one (statistics; see generate_shape).
    int redraws = 0;
};

/// Relative extent difference below which the generator treats two parts as equivalent
/// (stricter than the geometry stage's 0.1, pipeline/geometry/equivalence.h, to leave a margin).
inline constexpr double kGeneratorEquivalenceThreshold = 0.12;

/// Generates shape `index` of category `category` for data-set seed `seed`. Draws whose part
/// count falls outside 2..20, or whose parts that are not copies of each other have canonical
/// extents within kGeneratorEquivalenceThreshold (validate.h, extent_classes), are re-drawn.
SynthShape generate_shape(Category category, std::uint64_t seed, int index);

/// Data-set options (`partasm synth`).
struct SynthOptions {
    /// Categories to generate; empty = all.
    std::vector<Category> categories;
    /// Shapes per category.
    int count = 100;
    /// Data-set seed.
    std::uint64_t seed = 0;
    /// Output folder for <id>.glb files and manifest.json; empty: generate in memory only
    /// (statistics).
    std::string out_dir;
    /// Worker threads; 0 = all cores (TBB default).
    int threads = 0;
};

/// Statistics of a generated set.
struct SynthStats {
    struct PerCategory {
        int shapes = 0;
        std::map<int, int> part_count_histogram;  ///< parts per shape -> shapes
        std::map<int, int> group_size_histogram;  ///< copy-group size (>= 2) -> groups
        /// axis -> value -> shapes
        std::map<std::string, std::map<std::string, int>> variant_coverage;
        int min_parts = 0, max_parts = 0;
        double mean_parts = 0.0;
        double mean_triangles = 0.0;
        double parts_in_copy_groups = 0.0;  ///< fraction of parts that have an exact copy
        int distinct_variants = 0;          ///< distinct variant strings
        double mean_redraws = 0.0;          ///< rejected draws per shape (generate_shape)
    };
    std::map<std::string, PerCategory> categories;  ///< keyed by category name
    int shapes = 0;
    double seconds = 0.0;  ///< wall time of generation (and writing)
};

/// Generates the data set. With out_dir set, writes out_dir/<id>.glb (one node per part) and
/// out_dir/manifest.json (see docs/dataset.md), creating the folder. Throws Error(usage) for a
/// count < 0, Error(output) when a file cannot be written.
SynthStats generate_dataset(const SynthOptions& options);

/// The manifest entry of one shape (JSON object text): id, file, category, variant, features,
/// parts, labels, copy_groups, hierarchy, contacts, triangles.
std::string manifest_entry_json(const SynthShape& shape);

/// Human-readable statistics (part-count histograms, copy-group sizes, variant coverage).
std::string format_stats_text(const SynthStats& stats);
/// The same as a JSON object.
std::string format_stats_json(const SynthStats& stats);

}  // namespace partasm::pipeline::synth
