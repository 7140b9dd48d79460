// The template library of template retrieval (docs/model.md "Template retrieval"): assembled
// training shapes, each part described by its canonical cloud's box extents, its mean absolute
// spread about its centroid and its centroid's offset from the box centre along each canonical
// axis and the size of its equivalence class, with the parts' true poses. A kit is matched to every
// template by a linear assignment (model/engine/matching.h) of its parts to the template's, plus
// what their difference in real size costs (RetrievalOptions::scale_weight); the cheapest template
// lends each part the pose of the part it was matched to. model/engine/retrieval.h serves it as a
// Predictor.
//
// A library is a folder of two files, like a network model file (docs/model.md "Model files"):
//   model.json           {"format": "partasm-templates", "format_version": 1, "points": n,
//                         "weights": "templates.safetensors", "weights_sha256": "...",
//                         "options": {...}, "templates": [{"id", "category", "parts"}, ...],
//                         "dataset": {...}}
//   templates.safetensors  "descriptors" F32 [parts, 7]: extent xyz, spread xyz, class size;
//                          "poses" F32 [parts, 7]: the part's true pose (io::PoseMatrix rows),
//                          the templates' parts one after another in model.json's order;
//                          "centres" F32 [templates, 3]: each template's assembled_centre()
//                          (optional: libraries written before 2026-12-24 lack it, and their
//                          templates read as centred on the origin, as a data set's shapes are);
//                          "scales" F32 [templates, 1]: each template's scale, metres (optional:
//                          without it no sizes are compared);
//                          "offsets" F32 [parts, 3]: each part's PartDescriptor::offset
//                          (optional: without it, a library written before offsets were
//                          compared, none are);
//                          "clouds" F32 [parts, 3 kTemplateCloudPoints]: each part's first
//                          kTemplateCloudPoints canonical points, x y z in turn (optional:
//                          without it, a library written before 2026-12-25, no part is turned,
//                          RetrievalOptions::orient).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "io/safetensors.h"
#include "io/shape_record.h"

namespace partasm::model {

/// The "format" tag of a template library's model.json.
inline constexpr const char* kTemplatesFormat = "partasm-templates";
/// Most parts of one template (a library with more is Error(format)): as a network's max_parts.
inline constexpr std::size_t kMaxTemplateParts = 256;
/// Most points per part the descriptors may be computed from (as a network's points).
inline constexpr int kMaxTemplatePoints = 8192;
/// Canonical points per template part kept for turning a kit part onto it (RetrievalOptions::
/// orient): the first ones of its cloud, which farthest-point sampling spreads over the part.
inline constexpr int kTemplateCloudPoints = 32;
/// The cheapest templates by match cost that RetrievalOptions::shape_weight ranks again.
inline constexpr std::size_t kShapeRerank = 10;

/// How a kit is compared with a template. Defaults chosen on the val splits (synth val and the
/// corpus's val split, docs/assembly.md "Template retrieval").
struct RetrievalOptions {
    /// Weight of the spread difference beside the extent difference (both L1, normalized units).
    double spread_weight = 2.0;
    /// Cost of matching two parts whose equivalence classes differ in size (a pair of legs to a
    /// single board).
    double class_weight = 0.1;
    /// A part left without a partner (the kit and the template differ in part count) costs this
    /// times the sum of its extents.
    double unmatched_weight = 1.0;
    /// A kit whose cheapest template costs at least this per kit part is *unlike* every template
    /// (TemplateSource::unlike: `assemble` warns, reports say so). Not part of the matching.
    /// Chosen on the val splits (docs/model.md "Template retrieval"): of the real val kits, those
    /// at or past 0.25 had 12.9 % of their parts right, those below 52.4 %.
    double unlike_cost = 0.25;
    /// Categories whose templates compete only for a kit of that category (`--category`,
    /// `eval --by-category`), never for a kit drawn against every template: the bundled library's
    /// "other" (doors, windows, appliances of the real corpus), which would draw furniture kits
    /// away from furniture designs (docs/model.md "Template retrieval").
    std::vector<std::string> request_only;
    /// What a request-only template pays per kit part, on top of its match cost, to compete for
    /// a kit drawn against every template (no category asked for): it is copied only when it is
    /// that much more alike than every other template. Infinity (the default, and a library file
    /// without the key): never. The bundled library: 0.3, chosen on the val splits (docs/model.md
    /// "Categories"). Not part of the match cost that reports and `unlike_cost` read.
    double request_only_cost = std::numeric_limits<double>::infinity();
    /// Weight of the difference in real size: a kit pays this per kit part times |ln(s_kit /
    /// s_template)|, s the shapes' scale (their largest canonical part extent) in metres, the
    /// log ratio capped at kScaleRatioCap. Descriptors are in normalized units, so without it a
    /// 2 m bed and a 1.2 m table of like proportions match equally well. Chosen on the val splits
    /// (docs/model.md "Real size"). Off where either scale is unknown (a library written before
    /// 2026-12-24 holds none).
    double scale_weight = 0.05;
    /// Weight of the difference in how far each part's centroid lies off its box centre
    /// (PartDescriptor::offset, compared as magnitudes: L1 of ||o_a| - |o_b||, normalized units):
    /// a tapered leg, a cone-shaped shade or an L-shaped side from a straight, symmetric part of
    /// the same box. Chosen on the val splits and the corpus train split left one out
    /// (docs/model.md "Offsets"). Off for a library that holds no offsets.
    double offset_weight = 3.0;
    /// How far the lent layout follows the kit's part sizes: the lent positions are stretched
    /// along each object axis by f^stretch about the template's centre, f the least-squares ratio
    /// of the paired kit parts' extents along that axis to their template parts' (both turned by
    /// the lent rotations), clamped to [1 / kStretchLimit, kStretchLimit]. A kit whose top is
    /// wider than the template's gets its legs set further apart; below 1 because some parts
    /// (legs, rails, handles) keep their size in a larger design. 0: the positions as the
    /// template holds them, and what a library file without the key gets (libraries made before
    /// 2026-12-25). Chosen on the val splits and the corpus train split left one out
    /// (docs/model.md "Stretch").
    double stretch = 0.75;
    /// How much better a turn must lay a kit part onto its template part for the copied rotation
    /// to be turned by it. A kit part's canonical frame (PCA, docs/geometry.md) may order or
    /// direct its axes otherwise than its template part's does (a near-cubic seat shell, a part
    /// whose extents are close), and the copied rotation then turns it the wrong way. Of the 24
    /// axis-aligned rotations Q of the kit part's canonical frame, the one whose symmetric Chamfer
    /// distance from the kit part's cloud (kTemplateCloudPoints points, both centred on their
    /// means) to the template part's is least is applied (the lent rotation R becomes R Q) when
    /// that distance is below `orient` times the unturned one's; a part that a turn maps onto
    /// itself (a box, a cylinder) turns, if at all, by one of its own symmetries, which moves
    /// none of it. 0: no part is turned, and what a library file without the
    /// key gets; a library without clouds (written before 2026-12-25) turns none either. One-
    /// sample assembly only: in-process assembly fits the placed parts as copied (turning made
    /// it worse on every val set, docs/model.md "Orientation"). Chosen on the val splits and the
    /// corpus train split left one out (docs/model.md "Orientation").
    double orient = 0.7;
    /// Weight of the parts' shapes in the choice among the kShapeRerank cheapest templates: each
    /// is ranked again by its match cost (plus what a request-only template is held back by)
    /// plus this times TemplateLibrary::shape_distance(), the kit's parts' Chamfer distances to
    /// their template parts, each part turned as well as it can be. The descriptors compare boxes,
    /// spreads and offsets; two designs of like boxes differ in how their parts are shaped. The
    /// reported cost (and `unlike_cost`'s test, on the cheapest template) stays the match's. 0: the
    /// cheapest template wins, and what a library file without the key gets; a library without
    /// clouds ranks by cost alone. One-sample assembly and Min-of-K (sample k is the k-th of the
    /// new ranking, templates past the kShapeRerank cheapest following in cost order);
    /// in-process assembly ranks by how the placed parts fit. Chosen on the val
    /// splits and the corpus train split left one out (docs/model.md "Shapes in the ranking").
    double shape_weight = 3.0;
    /// In-process assembly (`assemble --fixed`, eval's in-process metric): a part to place whose
    /// twin (a part of its equivalence class) is placed takes the free mirror slot of that twin
    /// nearest to where the moved template puts it (pipeline/geometry/mirror_completion.h; the
    /// planes across which the placed parts mirror onto each other, a slot free where no twin
    /// stands). This is the slot tolerance, normalized units (MirrorCompletionOptions::tolerance).
    /// A template lends the layout of another design; the kit's own placed twins say where a
    /// left arm's right twin stands. 0: the template's poses as they are, and what a library file
    /// without the key gets. Chosen on the val splits and the corpus train split left one out
    /// (docs/model.md "Mirror slots").
    double mirror = 0.05;
    /// The share of the placed parts (and at least two) that must map onto placed parts of their
    /// class across a plane for it to be a mirror plane (MirrorCompletionOptions::min_support),
    /// in [0, 1]. Chosen with `mirror`.
    double mirror_support = 0.6;
    /// In-process assembly ranks the kInprocessRerank cheapest templates by how well they fit the
    /// placed parts (the mean squared distance left after the rigid fit, normalized units^2) plus
    /// this times their match cost per kit part: the placed parts say where the template must
    /// stand, the match how alike its design is to the whole kit. A few placed parts fit many
    /// designs; without the cost the best fit wins whatever the rest of it is like. 0: the fit
    /// alone (the cost breaks ties), and what a library file without the key gets. Chosen on the
    /// val splits and the corpus train split left one out (docs/model.md "In-process assembly").
    double inprocess_cost_weight = 0.1;
    /// In-process assembly: of the kInprocessFloatWindow best-ranked templates, those whose poses
    /// leave a part to place farther than this (normalized units, closest points) from every
    /// other part of the kit go behind the others, so that the best template that sets each part
    /// against the rest lends its poses. Every part of a piece of furniture touches another; a
    /// template of another design may put the missing part in the air. 0: the ranking as it is,
    /// and what a library file without the key gets. Chosen on the val splits and the corpus
    /// train split left one out (docs/model.md "Floating parts").
    double inprocess_float_gap = 0.1;
    /// In-process assembly adds this times the neighbours' misfit to the rank of each template
    /// (beside the fit and the match cost): for each part to place, the placed part it stands
    /// nearest to in the template's layout, and how far (normalized units) the fitted template
    /// puts that part from where it is, the mean over the parts to place. A template may fit the
    /// placed parts as a whole and misplace the very ones the missing part stands against. 0:
    /// not counted, and what a library file without the key gets. Chosen on the val splits and
    /// the corpus train split left one out (docs/model.md "Neighbours in-process").
    double inprocess_neighbour_weight = 0.1;
    /// Min-of-K (more than one sample): of the kDistinctPool x K cheapest templates, in their
    /// ranked order, one whose lent poses place every kit part within this Chamfer distance
    /// (normalized units, squared, the part accuracy's test; 32 points per part) of where an
    /// earlier-kept sample places that part or one of its class goes behind the others: it
    /// would add no part the earlier one does not place alike. Sample 0, the one-sample result,
    /// never changes. 0: the K best as ranked, and what a library file without the key gets.
    /// docs/model.md "Distinct samples".
    double distinct_samples = 0.01;
    /// Min-of-K without a category (neither PredictOptions::category nor own_category) and K
    /// above this: the
    /// samples from this one on are first the cheapest template (by match cost) of each
    /// category of the library that the samples before it do not hold, cheapest first (a
    /// request-only category too, as if the kit were of it), then the rest in order. A kit
    /// unlike every design of its nearest kind gets the nearest design of every other kind
    /// among its samples. 0: no category is brought in, and what a library file without the
    /// key gets. Chosen on the val splits (docs/model.md "Distinct samples").
    double cover_categories_from = 7;
};

/// Min-of-K with RetrievalOptions::distinct_samples draws its K samples from this many times K
/// of the cheapest templates (chosen on the val splits: 3 and 10 against 5).
inline constexpr std::size_t kDistinctPool = 5;

/// The stretch factor of a lent layout (RetrievalOptions::stretch) is kept in [1/3, 3]: a kit
/// far larger or smaller than its template along one axis is not a stretched copy of it.
inline constexpr double kStretchLimit = 3.0;

/// Beyond a size ratio of 8 every template pays the same (ln 8): a kit in other units than its
/// file says (centimetres, millimetres, inches read as metres: factors of 25 and more) is then
/// matched by its proportions alone, not drawn to the largest or smallest designs.
inline constexpr double kScaleRatioCap = 2.0794415416798357;  // ln 8

nlohmann::json to_json(const RetrievalOptions& options);
/// Missing keys keep their defaults, but for the options added after libraries were written
/// (`stretch`, `orient`, `shape_weight`, `mirror`, `inprocess_cost_weight`,
/// `inprocess_float_gap`, `inprocess_neighbour_weight`, `distinct_samples`,
/// `cover_categories_from`: 0, what such a library
/// was made without); an unknown key, a wrong type, a negative weight or a `mirror_support` above
/// 1 throws Error(format).
RetrievalOptions retrieval_options_from_json(const nlohmann::json& j);

/// One part as the matching sees it.
struct PartDescriptor {
    Eigen::Vector3f extent = Eigen::Vector3f::Zero();  ///< box extent along the canonical axes
    Eigen::Vector3f spread = Eigen::Vector3f::Zero();  ///< mean |c - centroid| per axis
    int class_size = 1;                                ///< parts in its equivalence class
    /// Centroid minus box centre per canonical axis: 0 for a part symmetric about its box's
    /// mid-planes, up to half the extent for one whose points gather at one side.
    Eigen::Vector3f offset = Eigen::Vector3f::Zero();
};

/// The descriptors of a record's parts, from the first `points` points of each (0: all).
std::vector<PartDescriptor> describe_parts(const io::ShapeRecord& record, int points);

/// The centre of the axis-aligned box of a shape's parts' first `points` points (0: all) posed
/// by `poses` (parts x 7): where an assembled shape sits. A preprocessed shape is centred on its
/// meshes' box (docs/dataset.md), so its own value is near, not exactly at, the origin.
Eigen::Vector3f assembled_centre(const io::ShapeRecord& record, const io::PoseMatrix& poses,
                                 int points);

/// A kit matched to one template.
struct TemplateMatch {
    std::size_t template_index = 0;
    double cost = 0.0;
    /// assignment[i] = the template part lending kit part i its pose, or -1 when none was left
    /// for it (then the template part nearest in descriptor lends it, shared).
    std::vector<int> assignment;
};

class TemplateLibrary {
public:
    struct Template {
        std::string id;
        std::string category;
        std::vector<PartDescriptor> parts;
        io::PoseMatrix poses;  ///< parts x 7, the assembled poses
        /// assembled_centre() of the template under its poses, from the library's points.
        Eigen::Vector3f centre = Eigen::Vector3f::Zero();
        /// The shape's scale (ShapeRecord::scale: its largest canonical part extent) in its data
        /// set's units, metres for every data set partasm makes; 0: unknown.
        float scale = 0.0f;
        /// Per part, its first kTemplateCloudPoints canonical points (fewer where the part has
        /// fewer); empty in a library read without clouds.
        std::vector<io::PointMatrix> clouds;
    };

    TemplateLibrary() = default;
    /// An empty library whose descriptors read `points` points per part. Throws Error(usage)
    /// outside [1, kMaxTemplatePoints].
    explicit TemplateLibrary(int points, const RetrievalOptions& options = {});
    /// Adds an assembled shape (its true poses) as a template; only its descriptors and poses are
    /// kept, so shapes can be read and added one at a time. Throws Error(usage) when it has no
    /// parts, more than kMaxTemplateParts, or fewer points per part than the library reads.
    void add(const io::ShapeRecord& shape);
    /// The library of these shapes (add() for each).
    static TemplateLibrary build(const std::vector<const io::ShapeRecord*>& shapes, int points,
                                 const RetrievalOptions& options = {});
    /// Reads a library folder or its model.json. Throws Error(input) when unreadable,
    /// Error(format) "<file>: <problem>" for anything malformed (tensors of the wrong shape or
    /// with NaN, counts that disagree, a checksum that does not match).
    static TemplateLibrary load(const std::string& path);
    /// The same from model.json's contents and the weights file's tensors (`what` and
    /// `weights_what` name them in errors): what load() and the fuzzer
    /// (tests/fuzz/templates_fuzz.cpp) share.
    static TemplateLibrary parse(const nlohmann::json& info, const io::SafetensorsFile& weights,
                                 const std::string& what, const std::string& weights_what);
    /// True when `path` (a folder or a model.json) is a template library (its format tag).
    /// False for anything else, also when unreadable (the model loaders then say why).
    static bool is_library(const std::string& path);
    /// Writes model.json + templates.safetensors into `dir` (created), each atomically.
    /// `dataset` goes to model.json's "dataset" field (null: the one it was loaded with).
    /// Throws Error(output).
    void save(const std::string& dir, const nlohmann::json& dataset = {}) const;

    const std::vector<Template>& templates() const { return templates_; }
    const RetrievalOptions& options() const { return options_; }
    void set_options(const RetrievalOptions& options) { options_ = options; }
    int points() const { return points_; }
    /// model.json's "dataset" (where the templates came from) of a loaded library; null otherwise.
    const nlohmann::json& dataset() const { return dataset_; }
    std::size_t max_parts() const;
    std::size_t part_count() const;

    /// The cost of kit `parts` against template t and its assignment.
    TemplateMatch match(const std::vector<PartDescriptor>& parts, std::size_t t) const;
    /// The same with `extra[i * P + j]` (P: template t's part count; parts.size() x P values)
    /// added to the cost of pairing kit part i with template part j: what in-process assembly
    /// pairs the placed parts by where they are. Throws Error(usage) on a size mismatch.
    TemplateMatch match(const std::vector<PartDescriptor>& parts, std::size_t t,
                        const std::vector<double>& extra) const;
    /// A lower bound of match(parts, t).cost from the cost matrix's row and column minima (no
    /// assignment solved): what best() prunes with.
    double lower_bound(const std::vector<PartDescriptor>& parts, std::size_t t) const;
    /// The k cheapest templates (fewer when the library is smaller), cheapest first; ties keep
    /// library order. The templates are solved in the order of their lower bounds, the search
    /// stops at the first whose bound exceeds the k-th cost so far, and an assignment stops as
    /// soon as it cannot beat that cost (solve_assignment's budget): the same result as solving
    /// every assignment. Deterministic, independent of the thread count.
    /// A non-empty `category` draws only the templates of that category (none: an empty list);
    /// an empty one every template outside the options' request_only categories, and those too
    /// when request_only_cost is finite, ranked at their cost plus request_only_cost per kit part
    /// (TemplateMatch::cost stays the match's).
    /// `exclude`, when set, is a template index that does not compete (a shape's own template
    /// in a leave-one-out evaluation, template_of()). `kit_scale` is the kit's scale in metres
    /// (0: unknown): each template's cost then includes scale_cost() (TemplateMatch::cost too).
    std::vector<TemplateMatch> best(const std::vector<PartDescriptor>& parts, std::size_t k,
                                    const std::string& category = {},
                                    std::optional<std::size_t> exclude = std::nullopt,
                                    double kit_scale = 0.0) const;
    /// What a kit of `parts` and scale `kit_scale` (metres) pays for template t's different real
    /// size (RetrievalOptions::scale_weight); 0 when either scale is unknown.
    double scale_cost(std::size_t parts, double kit_scale, std::size_t t) const;
    /// Whether the library's templates include shapes of the data set whose manifest.json hashes
    /// to `manifest_sha256` (model.json's dataset "sources", as `partasm templates` writes them).
    bool holds_dataset(const std::string& manifest_sha256) const;
    /// The template made from shape `shape_id` of that data set, or nullopt. The sources list the
    /// data sets in template order with their shape counts; a library whose "dataset" does not
    /// (hand-made, or counts that do not add up to its templates) holds no data set.
    std::optional<std::size_t> template_of(const std::string& shape_id,
                                           const std::string& manifest_sha256) const;
    /// The categories the templates have, sorted, each once ("" included when some have none).
    std::vector<std::string> categories() const;
    bool has_category(const std::string& category) const;
    /// Whether templates of `category` compete only when it is asked for (request_only).
    bool request_only(const std::string& category) const;
    /// Whether the templates' offsets are known (a library built here, or read with an
    /// "offsets" tensor): offset_weight counts only then.
    bool has_offsets() const { return offsets_; }
    /// Whether the templates' part clouds are known (a library built here, or read with a
    /// "clouds" tensor): RetrievalOptions::orient turns parts and shape_weight counts only then.
    bool has_clouds() const { return clouds_; }
    /// The sum over `kit`'s parts with a partner in match `m` of the least symmetric Chamfer
    /// distance, over the 24 axis-aligned turns, from the part's first kTemplateCloudPoints
    /// canonical points to its template part's (both centred on their means; normalized units
    /// squared): how unlike the paired parts are in shape. 0 for a library without clouds.
    double shape_distance(const io::ShapeRecord& kit, const TemplateMatch& m) const;
    /// What a kit of `parts` parts drawn with `category` ("" none) pays on top of template t's
    /// match cost to be ranked: request_only_cost per part for a request-only template when no
    /// category is asked for, else 0 (best() ranks by cost plus this).
    double held_back(std::size_t t, std::size_t parts, const std::string& category) const;
    /// The poses a match lends the kit's parts (parts x 7), as the template holds them; with
    /// `kit` (the kit's record, its parts in the order of `parts`), each copied rotation turned
    /// where the kit part lies better onto its template part so (RetrievalOptions::orient).
    io::PoseMatrix poses(const std::vector<PartDescriptor>& parts, const TemplateMatch& m,
                         const io::ShapeRecord* kit = nullptr) const;
    /// poses() (with `kit`, turned), the positions stretched to the kit's part sizes about the
    /// template's centre (RetrievalOptions::stretch; as poses() when it is 0): what in-process
    /// assembly fits onto the placed parts, without `kit`.
    io::PoseMatrix stretched_poses(const std::vector<PartDescriptor>& parts, const TemplateMatch& m,
                                   const io::ShapeRecord* kit = nullptr) const;
    /// The poses a match lends `kit`: stretched_poses() with the parts turned, moved as one so
    /// that the kit's assembled_centre() is where the template's is: a kit whose parts differ in
    /// size from the template's would otherwise sit off the centre its data set's shapes are
    /// normalized to (docs/model.md "Template retrieval"). A template's own shape gets back
    /// exactly its poses.
    io::PoseMatrix centred_poses(const io::ShapeRecord& kit,
                                 const std::vector<PartDescriptor>& parts,
                                 const TemplateMatch& m) const;

private:
    static TemplateLibrary load_checked(const std::filesystem::path& json_path);
    /// match(parts, t, extra), or nullopt as soon as its cost is known to exceed `budget`
    /// (solve_assignment's budget; every pair cost >= 0, as the options' weights are).
    std::optional<TemplateMatch> match_within(const std::vector<PartDescriptor>& parts,
                                              std::size_t t, const std::vector<double>& extra,
                                              double budget) const;

    std::vector<Template> templates_;
    RetrievalOptions options_;
    int points_ = 256;
    nlohmann::json dataset_;
    bool offsets_ = true;
    bool clouds_ = true;
};

/// The axis-aligned rotation (one of 24; identity when none does better enough) that lays
/// `kit_points` (its first kTemplateCloudPoints rows) onto `template_points` best, as
/// RetrievalOptions::orient describes: `points * Q^T` is the turned cloud. `margin` <= 0:
/// identity.
Eigen::Matrix3f best_turn(const io::PointMatrix& kit_points, const io::PointMatrix& template_points,
                          double margin);
/// The least symmetric Chamfer distance over the 24 axis-aligned turns of `kit_points` (its first
/// kTemplateCloudPoints rows) to `template_points`, both centred on their means.
double least_turned_chamfer(const io::PointMatrix& kit_points,
                            const io::PointMatrix& template_points);

}  // namespace partasm::model
