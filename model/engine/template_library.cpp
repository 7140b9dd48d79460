// The template library (model/engine/template_library.h).
#include "model/engine/template_library.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numeric>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/safetensors.h"
#include "io/sha256.h"
#include "model/engine/matching.h"
#include "model/engine/model_file.h"
#include "pipeline/geometry/axis_rotations.h"
#include "pipeline/geometry/cloud_chamfer.h"

namespace partasm::model {
namespace fs = std::filesystem;

namespace {

const std::string kWeightsName = "templates.safetensors";
constexpr int kDescriptorWidth = 7;

fs::path json_path_of(const std::string& path) {
    fs::path p = path;
    if (fs::is_directory(p)) p /= "model.json";
    return p;
}

// `offsets`: whether the library knows its templates' offsets (TemplateLibrary::has_offsets).
double part_cost(const PartDescriptor& a, const PartDescriptor& b, const RetrievalOptions& o,
                 bool offsets) {
    double c = double((a.extent - b.extent).cwiseAbs().sum()) +
               o.spread_weight * double((a.spread - b.spread).cwiseAbs().sum()) +
               (a.class_size != b.class_size ? o.class_weight : 0.0);
    if (offsets && o.offset_weight > 0)
        c += o.offset_weight * double((a.offset.cwiseAbs() - b.offset.cwiseAbs()).cwiseAbs().sum());
    return c;
}

// The rotation of row e of a pose matrix ([t, q], DGL-Net order).
Eigen::Matrix3f rotation_at(const io::PoseMatrix& poses, Eigen::Index e) {
    return Eigen::Quaternionf(poses(e, 3), poses(e, 4), poses(e, 5), poses(e, 6))
        .normalized()
        .toRotationMatrix();
}

double unmatched_cost(const PartDescriptor& a, const RetrievalOptions& o) {
    return o.unmatched_weight * double(a.extent.sum());
}

io::NamedTensor f32_tensor(std::string name, const std::vector<float>& values, std::int64_t rows,
                           std::int64_t cols) {
    io::NamedTensor t;
    t.name = std::move(name);
    t.dtype = io::TensorDType::f32;
    t.shape = {rows, cols};
    t.bytes.resize(values.size() * sizeof(float));
    if (!values.empty()) std::memcpy(t.bytes.data(), values.data(), t.bytes.size());
    return t;
}

// F32 [rows, cols] tensor `name`. A missing one throws Error(format), unless `optional`: then
// the result is empty.
std::vector<float> read_f32(const io::SafetensorsFile& f, const std::string& name,
                            std::int64_t rows, const std::string& what,
                            std::int64_t cols = kDescriptorWidth, bool optional = false) {
    const io::NamedTensor* t = f.find(name);
    if (!t && optional) return {};
    if (!t) throw Error(ErrorKind::format, fmt::format("{}: tensor '{}' is missing", what, name));
    if (t->dtype != io::TensorDType::f32 || t->shape.size() != 2 || t->shape[0] != rows ||
        t->shape[1] != cols)
        throw Error(ErrorKind::format,
                    fmt::format("{}: tensor '{}' must be F32 [{}, {}]", what, name, rows, cols));
    std::vector<float> v(static_cast<std::size_t>(t->numel()));
    if (!v.empty()) std::memcpy(v.data(), t->bytes.data(), v.size() * sizeof(float));
    for (float x : v)
        if (!std::isfinite(x))
            throw Error(ErrorKind::format,
                        fmt::format("{}: tensor '{}' holds NaN or infinity", what, name));
    return v;
}

// An integer field of a JSON object, or 0 when it is missing or not an integer (a float such as
// 1e82 would not fit: converting it is undefined behaviour, which the fuzzer found).
std::int64_t integer_field(const nlohmann::json& j, const char* key) {
    const auto it = j.find(key);
    if (it == j.end()) return 0;
    if (it->is_number_unsigned())
        return it->get<std::uint64_t>() > std::uint64_t(INT64_MAX) ? 0 : it->get<std::int64_t>();
    return it->is_number_integer() ? it->get<std::int64_t>() : 0;
}

// The format tag and version of a library's model.json. Throws Error(format) naming `what`.
void check_header(const nlohmann::json& info, const std::string& what) {
    if (!info.is_object())
        throw Error(ErrorKind::format, fmt::format("{}: not a JSON object", what));
    const auto format = info.find("format");
    if (format == info.end() || !format->is_string() || format->get<std::string>() != kTemplatesFormat)
        throw Error(ErrorKind::format,
                    fmt::format("{}: not a partasm template library (format tag)", what));
    if (integer_field(info, "format_version") != 1)
        throw Error(ErrorKind::format,
                    fmt::format("{}: format_version {} is not supported (expected 1)", what,
                                info.contains("format_version") ? info["format_version"].dump()
                                                                : std::string("(none)")));
}

// The numeric retrieval options as model.json names them. `absent` is what a library file
// without the key gets where that differs from the default (an option added after libraries
// were written: such a file was made without it); `max` bounds the accepted values.
struct NumberOption {
    const char* key;
    double RetrievalOptions::*field;
    double absent;  // NaN: the default
    double max;
};

constexpr double kDefault = std::numeric_limits<double>::quiet_NaN();
constexpr double kNoMax = std::numeric_limits<double>::infinity();

constexpr NumberOption kNumberOptions[] = {
    {"spread_weight", &RetrievalOptions::spread_weight, kDefault, kNoMax},
    {"class_weight", &RetrievalOptions::class_weight, kDefault, kNoMax},
    {"unmatched_weight", &RetrievalOptions::unmatched_weight, kDefault, kNoMax},
    {"unlike_cost", &RetrievalOptions::unlike_cost, kDefault, kNoMax},
    // Written only where finite: absent means never (JSON has no infinity).
    {"request_only_cost", &RetrievalOptions::request_only_cost, kDefault, kNoMax},
    {"scale_weight", &RetrievalOptions::scale_weight, kDefault, kNoMax},
    {"offset_weight", &RetrievalOptions::offset_weight, kDefault, kNoMax},
    // A library written before the stretch lends its positions as they are,
    {"stretch", &RetrievalOptions::stretch, 0.0, kNoMax},
    // nor does one written before the turns turn any part,
    {"orient", &RetrievalOptions::orient, 0.0, kNoMax},
    // or rank by the parts' shapes,
    {"shape_weight", &RetrievalOptions::shape_weight, 0.0, kNoMax},
    // or fill in-process parts into their twins' mirror slots,
    {"mirror", &RetrievalOptions::mirror, 0.0, kNoMax},
    {"mirror_support", &RetrievalOptions::mirror_support, kDefault, 1.0},
    // or rank in-process templates by their match cost too,
    {"inprocess_cost_weight", &RetrievalOptions::inprocess_cost_weight, 0.0, kNoMax},
    // or move in-process templates that leave a part floating behind the others,
    {"inprocess_float_gap", &RetrievalOptions::inprocess_float_gap, 0.0, kNoMax},
    // or count the in-process neighbours' misfit,
    {"inprocess_neighbour_weight", &RetrievalOptions::inprocess_neighbour_weight, 0.0, kNoMax},
    // or keep Min-of-K samples apart, or bring other categories into them.
    {"distinct_samples", &RetrievalOptions::distinct_samples, 0.0, kNoMax},
    {"cover_categories_from", &RetrievalOptions::cover_categories_from, 0.0, kNoMax},
};

}  // namespace

nlohmann::json to_json(const RetrievalOptions& o) {
    nlohmann::json j = {{"request_only", o.request_only}};
    for (const NumberOption& n : kNumberOptions)
        if (std::isfinite(o.*n.field)) j[n.key] = o.*n.field;
    return j;
}

RetrievalOptions retrieval_options_from_json(const nlohmann::json& j) {
    RetrievalOptions o;
    for (const NumberOption& n : kNumberOptions)
        if (!std::isnan(n.absent)) o.*n.field = n.absent;
    if (!j.is_object()) throw Error(ErrorKind::format, "retrieval options: not an object");
    for (const auto& [key, value] : j.items()) {
        if (key == "request_only") {
            if (!value.is_array())
                throw Error(ErrorKind::format,
                            "retrieval options: 'request_only' must be a list of categories");
            for (const nlohmann::json& c : value) {
                if (!c.is_string() || c.get<std::string>().empty())
                    throw Error(ErrorKind::format,
                                "retrieval options: 'request_only' must be a "
                                "list of category names");
                o.request_only.push_back(c.get<std::string>());
            }
            continue;
        }
        const std::string& name = key;  // a structured binding cannot be captured (clang, C++20)
        const NumberOption* n = std::find_if(std::begin(kNumberOptions), std::end(kNumberOptions),
                                             [&](const NumberOption& m) { return name == m.key; });
        if (n == std::end(kNumberOptions))
            throw Error(ErrorKind::format, fmt::format("retrieval options: unknown key '{}'", key));
        if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() < 0)
            throw Error(ErrorKind::format,
                        fmt::format("retrieval options: '{}' must be a number >= 0", key));
        if (value.get<double>() > n->max)
            throw Error(
                ErrorKind::format,
                fmt::format("retrieval options: '{}' must be a number in [0, {}]", key, n->max));
        o.*n->field = value.get<double>();
    }
    return o;
}

std::vector<PartDescriptor> describe_parts(const io::ShapeRecord& record, int points) {
    std::vector<PartDescriptor> out;
    out.reserve(record.part_count());
    for (std::size_t i = 0; i < record.part_count(); ++i) {
        const io::PointMatrix& p = record.points[i];
        const Eigen::Index n = points > 0 ? std::min<Eigen::Index>(points, p.rows()) : p.rows();
        PartDescriptor d;
        if (n > 0) {
            const auto cloud = p.topRows(n);
            d.extent = (cloud.colwise().maxCoeff() - cloud.colwise().minCoeff()).transpose();
            const Eigen::RowVector3f mean = cloud.colwise().mean();
            d.spread = (cloud.rowwise() - mean).cwiseAbs().colwise().mean().transpose();
            d.offset = (mean - 0.5f * (cloud.colwise().maxCoeff() + cloud.colwise().minCoeff()))
                           .transpose();
        }
        d.class_size = int(std::count(record.equivalence.begin(), record.equivalence.end(),
                                      record.equivalence[i]));
        out.push_back(d);
    }
    return out;
}

namespace {

// The Chamfer distances of the kit cloud (its first kTemplateCloudPoints points) to the template
// cloud, both centred, unturned and at the best of the 24 turns.
struct TurnFit {
    std::size_t turn = 0;  // index into turns(), 0 the identity
    double unturned = 0.0, best = 0.0;
};

// pipeline::axis_rotations() in single precision, the identity first.
const std::vector<Eigen::Matrix3f>& turns() {
    static const std::vector<Eigen::Matrix3f> t = [] {
        std::vector<Eigen::Matrix3f> out;
        for (const Eigen::Matrix3d& r : pipeline::axis_rotations()) out.push_back(r.cast<float>());
        return out;
    }();
    return t;
}

TurnFit fit_turn(const io::PointMatrix& kit_points, const io::PointMatrix& template_points) {
    const Eigen::Index n = std::min<Eigen::Index>(kTemplateCloudPoints, kit_points.rows());
    TurnFit f;
    if (n == 0 || template_points.rows() == 0) return f;
    Eigen::MatrixX3f k = kit_points.topRows(n);
    Eigen::MatrixX3f t = template_points;
    k.rowwise() -= k.colwise().mean();
    t.rowwise() -= t.colwise().mean();
    f.unturned = f.best = pipeline::cloud_chamfer(k, t);
    for (std::size_t q = 1; q < turns().size(); ++q) {
        const double c = pipeline::cloud_chamfer(k * turns()[q].transpose(), t);
        if (c < f.best) {
            f.best = c;
            f.turn = q;
        }
    }
    return f;
}

}  // namespace

Eigen::Matrix3f best_turn(const io::PointMatrix& kit_points, const io::PointMatrix& template_points,
                          double margin) {
    if (!(margin > 0)) return Eigen::Matrix3f::Identity();
    const TurnFit f = fit_turn(kit_points, template_points);
    return f.best < margin * f.unturned ? turns()[f.turn] : Eigen::Matrix3f::Identity();
}

double least_turned_chamfer(const io::PointMatrix& kit_points,
                            const io::PointMatrix& template_points) {
    return fit_turn(kit_points, template_points).best;
}

Eigen::Vector3f assembled_centre(const io::ShapeRecord& record, const io::PoseMatrix& poses,
                                 int points) {
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
    Eigen::Vector3f hi = -lo;
    for (std::size_t i = 0; i < record.part_count() && Eigen::Index(i) < poses.rows(); ++i) {
        const auto e = Eigen::Index(i);
        const Eigen::Matrix3f R = rotation_at(poses, e);
        const io::PointMatrix& c = record.points[i];
        const Eigen::Index n = points > 0 ? std::min<Eigen::Index>(points, c.rows()) : c.rows();
        if (n == 0) continue;
        const Eigen::MatrixX3f w = c.topRows(n) * R.transpose();  // rotated, untranslated
        const Eigen::Vector3f t = poses.row(e).head<3>().transpose();
        lo = lo.cwiseMin(w.colwise().minCoeff().transpose() + t);
        hi = hi.cwiseMax(w.colwise().maxCoeff().transpose() + t);
    }
    if (!(lo.array() <= hi.array()).all()) return Eigen::Vector3f::Zero();  // no points at all
    return 0.5f * (lo + hi);
}

// ---- TemplateLibrary ---------------------------------------------------------------------------

TemplateLibrary::TemplateLibrary(int points, const RetrievalOptions& options)
    : options_(options), points_(points) {
    if (points < 1 || points > kMaxTemplatePoints)
        throw Error(ErrorKind::usage,
                    fmt::format("templates: points must be in [1, {}]", kMaxTemplatePoints));
}

void TemplateLibrary::add(const io::ShapeRecord& r) {
    if (r.part_count() == 0)
        throw Error(ErrorKind::usage, fmt::format("templates: {}: no parts", r.shape_id));
    if (r.part_count() > kMaxTemplateParts)
        throw Error(ErrorKind::usage, fmt::format("templates: {}: {} parts, at most {}",
                                                  r.shape_id, r.part_count(), kMaxTemplateParts));
    if (r.points_per_part() < std::size_t(points_))
        throw Error(ErrorKind::usage,
                    fmt::format("templates: {}: {} points per part, the library reads {}",
                                r.shape_id, r.points_per_part(), points_));
    templates_.push_back({r.shape_id,
                          r.category,
                          describe_parts(r, points_),
                          r.poses,
                          assembled_centre(r, r.poses, points_),
                          std::isfinite(r.scale) && r.scale > 0 ? float(r.scale) : 0.0f,
                          {}});
    for (std::size_t i = 0; i < r.part_count(); ++i)
        templates_.back().clouds.push_back(
            r.points[i].topRows(std::min<Eigen::Index>(kTemplateCloudPoints, r.points[i].rows())));
    // A library that lacks some template's full clouds writes none (save()), so keep the flag
    // true only while every part has them.
    for (const io::PointMatrix& c : templates_.back().clouds)
        if (c.rows() < kTemplateCloudPoints) clouds_ = false;
}

TemplateLibrary TemplateLibrary::build(const std::vector<const io::ShapeRecord*>& shapes,
                                       int points, const RetrievalOptions& options) {
    TemplateLibrary lib(points, options);
    for (const io::ShapeRecord* r : shapes) lib.add(*r);
    return lib;
}

std::size_t TemplateLibrary::max_parts() const {
    std::size_t m = 0;
    for (const Template& t : templates_) m = std::max(m, t.parts.size());
    return m;
}

std::size_t TemplateLibrary::part_count() const {
    std::size_t m = 0;
    for (const Template& t : templates_) m += t.parts.size();
    return m;
}

TemplateMatch TemplateLibrary::match(const std::vector<PartDescriptor>& parts,
                                     std::size_t t) const {
    return match(parts, t, {});
}

TemplateMatch TemplateLibrary::match(const std::vector<PartDescriptor>& parts, std::size_t t,
                                     const std::vector<double>& extra) const {
    return *match_within(parts, t, extra, std::numeric_limits<double>::infinity());
}

std::optional<TemplateMatch> TemplateLibrary::match_within(const std::vector<PartDescriptor>& parts,
                                                           std::size_t t,
                                                           const std::vector<double>& extra,
                                                           double budget) const {
    const Template& tm = templates_.at(t);
    const int q = int(parts.size()), p = int(tm.parts.size()), n = std::max(q, p);
    if (!extra.empty() && extra.size() != std::size_t(q) * std::size_t(p))
        throw Error(
            ErrorKind::usage,
            fmt::format("template match: {} extra costs for {} x {} pairs", extra.size(), q, p));
    // Square cost matrix padded with "no partner" rows/columns.
    std::vector<double> cost(std::size_t(n) * n, 0.0);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            double c = 0.0;
            if (i < q && j < p)
                c = part_cost(parts[i], tm.parts[j], options_, offsets_) +
                    (extra.empty() ? 0.0 : extra[std::size_t(i) * std::size_t(p) + std::size_t(j)]);
            else if (i < q)
                c = unmatched_cost(parts[i], options_);
            else if (j < p)
                c = unmatched_cost(tm.parts[j], options_);
            cost[std::size_t(i) * n + j] = c;
        }
    const std::vector<int> a = solve_assignment(cost, n, budget);
    if (a.empty() && n > 0) return std::nullopt;
    TemplateMatch m;
    m.template_index = t;
    m.assignment.assign(std::size_t(q), -1);
    for (int i = 0; i < n; ++i) {
        m.cost += cost[std::size_t(i) * n + a[i]];
        if (i < q && a[i] < p) m.assignment[i] = a[i];
    }
    return m;
}

double TemplateLibrary::lower_bound(const std::vector<PartDescriptor>& parts,
                                    std::size_t t) const {
    // Every row and every column of the padded cost matrix is paid once: the sum of the row
    // minima and the sum of the column minima both bound the assignment's cost from below.
    const Template& tm = templates_.at(t);
    const std::size_t q = parts.size(), p = tm.parts.size();
    std::vector<double> col(p, std::numeric_limits<double>::infinity());
    double rows = 0.0;
    for (std::size_t i = 0; i < q; ++i) {
        double m = p < q ? unmatched_cost(parts[i], options_) : std::numeric_limits<double>::infinity();
        for (std::size_t j = 0; j < p; ++j) {
            const double c = part_cost(parts[i], tm.parts[j], options_, offsets_);
            m = std::min(m, c);
            col[j] = std::min(col[j], c);
        }
        rows += m;
    }
    double cols = 0.0;
    for (std::size_t j = 0; j < p; ++j)
        cols += q < p ? std::min(col[j], unmatched_cost(tm.parts[j], options_)) : col[j];
    // Padding rows (p > q) cost at least 0, padding columns likewise: nothing to add.
    return std::max(rows, cols);
}

std::vector<std::string> TemplateLibrary::categories() const {
    std::vector<std::string> out;
    for (const Template& t : templates_) out.push_back(t.category);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

bool TemplateLibrary::has_category(const std::string& category) const {
    return std::any_of(templates_.begin(), templates_.end(),
                       [&](const Template& t) { return t.category == category; });
}

bool TemplateLibrary::request_only(const std::string& category) const {
    const std::vector<std::string>& r = options_.request_only;
    return std::find(r.begin(), r.end(), category) != r.end();
}

double TemplateLibrary::scale_cost(std::size_t parts, double kit_scale, std::size_t t) const {
    const double s = templates_.at(t).scale;
    // At the library's precision (float), so that a template's own shape costs exactly 0.
    const double k = double(float(kit_scale));
    if (!(k > 0) || !(s > 0) || options_.scale_weight == 0) return 0.0;
    return options_.scale_weight * double(parts) *
           std::min(kScaleRatioCap, std::abs(std::log(k / s)));
}

double TemplateLibrary::held_back(std::size_t t, std::size_t parts,
                                  const std::string& category) const {
    return category.empty() && request_only(templates_.at(t).category)
               ? options_.request_only_cost * double(parts)
               : 0.0;
}

double TemplateLibrary::shape_distance(const io::ShapeRecord& kit, const TemplateMatch& m) const {
    const Template& tm = templates_.at(m.template_index);
    if (!clouds_) return 0.0;
    double sum = 0.0;
    for (std::size_t i = 0; i < m.assignment.size() && i < kit.part_count(); ++i) {
        const int j = m.assignment[i];
        if (j < 0 || std::size_t(j) >= tm.clouds.size()) continue;
        sum += least_turned_chamfer(kit.points[i], tm.clouds[std::size_t(j)]);
    }
    return sum;
}

std::vector<TemplateMatch> TemplateLibrary::best(const std::vector<PartDescriptor>& parts,
                                                 std::size_t k, const std::string& category,
                                                 std::optional<std::size_t> exclude,
                                                 double kit_scale) const {
    // Without a category, a request-only template competes only at request_only_cost per kit
    // part more than its match cost (never when that is infinite); the ranking is by that sum,
    // the reported cost stays the match's.
    const auto extra = [&](std::size_t t) { return held_back(t, parts.size(), category); };
    const auto before = [&](const TemplateMatch& a, const TemplateMatch& b) {
        const double ca = a.cost + extra(a.template_index), cb = b.cost + extra(b.template_index);
        return ca != cb ? ca < cb : a.template_index < b.template_index;
    };
    k = std::min(k, templates_.size());
    // Best first: the templates that may compete, by their lower bound (plus what their size and
    // a request-only category add, which the bound cannot lower); once the bound of the next is
    // above the k-th best cost so far, no later one can enter (ties go to the earlier template,
    // which before() keeps; the margin keeps rounding from deciding). The same k as solving
    // every assignment, with fewer solved than in library order, where the k-th cost falls
    // slowly.
    struct Candidate {
        double bound, size;
        std::size_t t;
    };
    std::vector<Candidate> order;
    order.reserve(templates_.size());
    for (std::size_t t = 0; t < templates_.size() && k > 0; ++t) {
        if (t == exclude) continue;
        if (!category.empty() ? templates_[t].category != category : !std::isfinite(extra(t)))
            continue;
        const double size = scale_cost(parts.size(), kit_scale, t);
        order.push_back({lower_bound(parts, t) + size + extra(t), size, t});
    }
    std::sort(order.begin(), order.end(), [](const Candidate& a, const Candidate& b) {
        return a.bound != b.bound ? a.bound < b.bound : a.t < b.t;
    });
    std::vector<TemplateMatch> kept;  // the k best so far, sorted
    kept.reserve(k + 1);
    for (const Candidate& c : order) {
        if (kept.size() == k &&
            c.bound > kept.back().cost + extra(kept.back().template_index) + 1e-9)
            break;
        // A template that cannot beat the k-th stops its assignment as soon as that is known.
        const double budget =
            kept.size() == k
                ? kept.back().cost + extra(kept.back().template_index) - c.size - extra(c.t) + 1e-9
                : std::numeric_limits<double>::infinity();
        std::optional<TemplateMatch> solved = match_within(parts, c.t, {}, budget);
        if (!solved) continue;
        TemplateMatch m = std::move(*solved);
        m.cost += c.size;
        if (kept.size() == k && !before(m, kept.back())) continue;
        kept.insert(std::upper_bound(kept.begin(), kept.end(), m, before), std::move(m));
        if (kept.size() > k) kept.pop_back();
    }
    return kept;
}

namespace {

// The templates of each data set in model.json's dataset "sources": [first, last) per source, or
// empty when the sources do not account for every template in order.
struct SourceRange {
    std::string manifest_sha256;
    std::size_t first = 0, last = 0;
};

std::vector<SourceRange> source_ranges(const nlohmann::json& dataset, std::size_t templates) {
    std::vector<SourceRange> out;
    if (!dataset.is_object() || !dataset.contains("sources") || !dataset["sources"].is_array())
        return {};
    std::size_t next = 0;
    for (const nlohmann::json& src : dataset["sources"]) {
        if (!src.is_object() || !src.contains("manifest_sha256") || !src.contains("shapes") ||
            !src["manifest_sha256"].is_string() || !src["shapes"].is_number_unsigned())
            return {};
        const std::size_t n = src["shapes"].get<std::size_t>();
        if (n > templates - next) return {};  // more shapes than templates left (no overflow)
        out.push_back({src["manifest_sha256"].get<std::string>(), next, next + n});
        next += n;
    }
    if (next != templates) return {};
    return out;
}

}  // namespace

bool TemplateLibrary::holds_dataset(const std::string& manifest_sha256) const {
    for (const SourceRange& r : source_ranges(dataset_, templates_.size()))
        if (r.manifest_sha256 == manifest_sha256 && r.last > r.first) return true;
    return false;
}

std::optional<std::size_t> TemplateLibrary::template_of(const std::string& shape_id,
                                                        const std::string& manifest_sha256) const {
    for (const SourceRange& r : source_ranges(dataset_, templates_.size())) {
        if (r.manifest_sha256 != manifest_sha256) continue;
        for (std::size_t t = r.first; t < r.last; ++t)
            if (templates_[t].id == shape_id) return t;
    }
    return std::nullopt;
}

io::PoseMatrix TemplateLibrary::poses(const std::vector<PartDescriptor>& parts,
                                      const TemplateMatch& m, const io::ShapeRecord* kit) const {
    const Template& tm = templates_.at(m.template_index);
    io::PoseMatrix out(Eigen::Index(parts.size()), 7);
    for (std::size_t i = 0; i < parts.size(); ++i) {
        int j = m.assignment.at(i);
        if (j < 0) {  // more kit parts than template parts: the most similar one lends its pose
            double best = 0.0;
            for (std::size_t c = 0; c < tm.parts.size(); ++c) {
                const double v = part_cost(parts[i], tm.parts[c], options_, offsets_);
                if (j < 0 || v < best) {
                    best = v;
                    j = int(c);
                }
            }
        }
        out.row(Eigen::Index(i)) = tm.poses.row(j);
        if (kit != nullptr && clouds_ && options_.orient > 0 && i < kit->part_count() &&
            std::size_t(j) < tm.clouds.size()) {
            const Eigen::Matrix3f Q =
                best_turn(kit->points[i], tm.clouds[std::size_t(j)], options_.orient);
            if (!Q.isIdentity()) {
                Eigen::Quaternionf q(rotation_at(tm.poses, j) * Q);
                if (q.w() < 0) q.coeffs() = -q.coeffs();
                out(Eigen::Index(i), 3) = q.w();
                out(Eigen::Index(i), 4) = q.x();
                out(Eigen::Index(i), 5) = q.y();
                out(Eigen::Index(i), 6) = q.z();
            }
        }
    }
    return out;
}

namespace {

// The factor per object axis that the lent layout is stretched by (RetrievalOptions::stretch):
// the least-squares ratio of the paired kit parts' extents to their template parts', both turned
// by the lent rotation, to the power `stretch`. Kit parts without a partner do not count.
Eigen::Vector3f stretch_factors(const std::vector<PartDescriptor>& parts,
                                const std::vector<PartDescriptor>& template_parts,
                                const TemplateMatch& m, const io::PoseMatrix& lent,
                                double stretch) {
    Eigen::Vector3d num = Eigen::Vector3d::Zero(), den = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < parts.size(); ++i) {
        const int j = m.assignment[i];
        if (j < 0) continue;
        const Eigen::Matrix3f R = rotation_at(lent, Eigen::Index(i)).cwiseAbs();
        const Eigen::Vector3d k = (R * parts[i].extent).cast<double>(),
                              t = (R * template_parts[std::size_t(j)].extent).cast<double>();
        num += k.cwiseProduct(t);
        den += t.cwiseProduct(t);
    }
    Eigen::Vector3f f = Eigen::Vector3f::Ones();
    for (int a = 0; a < 3; ++a)
        if (den[a] > 1e-12)
            f[a] = float(
                std::pow(std::clamp(num[a] / den[a], 1.0 / kStretchLimit, kStretchLimit), stretch));
    return f;
}

}  // namespace

io::PoseMatrix TemplateLibrary::stretched_poses(const std::vector<PartDescriptor>& parts,
                                                const TemplateMatch& m,
                                                const io::ShapeRecord* kit) const {
    io::PoseMatrix out = poses(parts, m, kit);
    const Template& tm = templates_.at(m.template_index);
    if (options_.stretch > 0) {
        const Eigen::Vector3f f = stretch_factors(parts, tm.parts, m, out, options_.stretch);
        if ((f.array() != 1.0f).any())  // a template's own shape keeps its poses to the bit
            for (Eigen::Index e = 0; e < out.rows(); ++e)
                out.row(e).head<3>() =
                    (tm.centre + f.cwiseProduct(out.row(e).head<3>().transpose() - tm.centre))
                        .transpose();
    }
    return out;
}

io::PoseMatrix TemplateLibrary::centred_poses(const io::ShapeRecord& kit,
                                              const std::vector<PartDescriptor>& parts,
                                              const TemplateMatch& m) const {
    io::PoseMatrix out = stretched_poses(parts, m, &kit);
    const Eigen::Vector3f shift =
        templates_.at(m.template_index).centre - assembled_centre(kit, out, points_);
    out.leftCols<3>().rowwise() += shift.transpose();
    return out;
}

void TemplateLibrary::save(const std::string& dir, const nlohmann::json& dataset) const {
    std::vector<float> desc, poses, centres, scales, offsets, clouds;
    desc.reserve(part_count() * kDescriptorWidth);
    poses.reserve(part_count() * 7);
    nlohmann::json list = nlohmann::json::array();
    for (const Template& t : templates_) {
        for (std::size_t i = 0; i < t.parts.size(); ++i) {
            const PartDescriptor& d = t.parts[i];
            desc.insert(desc.end(), {d.extent.x(), d.extent.y(), d.extent.z(), d.spread.x(),
                                     d.spread.y(), d.spread.z(), float(d.class_size)});
            for (int c = 0; c < 7; ++c) poses.push_back(t.poses(Eigen::Index(i), c));
            offsets.insert(offsets.end(), {d.offset.x(), d.offset.y(), d.offset.z()});
            if (clouds_)
                for (Eigen::Index p = 0; p < kTemplateCloudPoints; ++p)
                    for (int c = 0; c < 3; ++c) clouds.push_back(t.clouds[i](p, c));
        }
        centres.insert(centres.end(), {t.centre.x(), t.centre.y(), t.centre.z()});
        scales.push_back(t.scale);
        list.push_back({{"id", t.id}, {"category", t.category}, {"parts", t.parts.size()}});
    }
    io::SafetensorsFile file;
    const auto rows = std::int64_t(part_count());
    file.tensors.push_back(f32_tensor("descriptors", desc, rows, kDescriptorWidth));
    file.tensors.push_back(f32_tensor("poses", poses, rows, 7));
    file.tensors.push_back(f32_tensor("centres", centres, std::int64_t(templates_.size()), 3));
    file.tensors.push_back(f32_tensor("scales", scales, std::int64_t(templates_.size()), 1));
    if (offsets_) file.tensors.push_back(f32_tensor("offsets", offsets, rows, 3));
    if (clouds_)
        file.tensors.push_back(f32_tensor("clouds", clouds, rows, kTemplateCloudPoints * 3));
    const std::string bytes = io::encode_safetensors(file);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw Error(ErrorKind::output, fmt::format("{}: cannot create: {}", dir, ec.message()));
    io::write_file_atomic((fs::path(dir) / kWeightsName).string(), bytes);
    const nlohmann::json info = {{"format", kTemplatesFormat},
                                 {"format_version", 1},
                                 {"points", points_},
                                 {"weights", kWeightsName},
                                 {"weights_sha256", io::sha256_hex(bytes)},
                                 {"options", to_json(options_)},
                                 {"dataset", dataset.is_null() ? dataset_ : dataset},
                                 {"templates", list}};
    io::write_file_atomic((fs::path(dir) / "model.json").string(), info.dump(2) + "\n");
}

bool TemplateLibrary::is_library(const std::string& path) {
    try {
        const nlohmann::json j =
            nlohmann::json::parse(io::read_file(json_path_of(path).string()), nullptr, false);
        return j.is_object() && j.value("format", "") == kTemplatesFormat;
    } catch (const std::exception&) {
        return false;
    }
}

TemplateLibrary TemplateLibrary::load(const std::string& path) {
    const fs::path jp = json_path_of(path);
    const std::string what = jp.string();
    try {
        return load_checked(jp);
    } catch (const nlohmann::json::exception& e) {  // a field of the wrong JSON type
        throw Error(ErrorKind::format, fmt::format("{}: {}", what, e.what()));
    }
}

TemplateLibrary TemplateLibrary::load_checked(const std::filesystem::path& jp) {
    const std::string what = jp.string();
    const nlohmann::json info = nlohmann::json::parse(io::read_file(what), nullptr, false);
    check_header(info, what);  // before the weights are read: a wrong file says so first
    std::string wpath;
    const io::SafetensorsFile file = read_weights_file(jp, info, kWeightsName, &wpath);
    return parse(info, file, what, wpath);
}

TemplateLibrary TemplateLibrary::parse(const nlohmann::json& info, const io::SafetensorsFile& file,
                                       const std::string& what, const std::string& wpath) {
    auto bad = [&](const std::string& why) {
        return Error(ErrorKind::format, fmt::format("{}: {}", what, why));
    };
    try {
        check_header(info, what);
        TemplateLibrary lib;
        const std::int64_t points = integer_field(info, "points");
        if (points < 1 || points > kMaxTemplatePoints)
            throw bad(fmt::format("points must be an integer in [1, {}]", kMaxTemplatePoints));
        lib.points_ = int(points);
        if (info.contains("options")) {
            try {
                lib.options_ = retrieval_options_from_json(info["options"]);
            } catch (const Error& e) {
                throw bad(e.what());
            }
        }
        if (info.contains("dataset")) lib.dataset_ = info["dataset"];
        if (!info.contains("templates") || !info["templates"].is_array() ||
            info["templates"].empty())
            throw bad("no templates");
        std::size_t rows = 0;
        for (const nlohmann::json& t : info["templates"]) {
            const std::int64_t parts = t.is_object() ? integer_field(t, "parts") : 0;
            if (parts < 1 || parts > std::int64_t(kMaxTemplateParts))
                throw bad(fmt::format("template '{}': {} parts (1 to {})", t.value("id", ""),
                                      parts, kMaxTemplateParts));
            rows += std::size_t(parts);
        }
        const std::vector<float> desc = read_f32(file, "descriptors", std::int64_t(rows), wpath);
        const std::vector<float> poses = read_f32(file, "poses", std::int64_t(rows), wpath);
        const std::vector<float> centres =
            read_f32(file, "centres", std::int64_t(info["templates"].size()), wpath, 3, true);
        const std::vector<float> scales =
            read_f32(file, "scales", std::int64_t(info["templates"].size()), wpath, 1, true);
        const std::vector<float> offsets =
            read_f32(file, "offsets", std::int64_t(rows), wpath, 3, true);
        lib.offsets_ = !offsets.empty();
        const std::vector<float> clouds =
            read_f32(file, "clouds", std::int64_t(rows), wpath, kTemplateCloudPoints * 3, true);
        lib.clouds_ = !clouds.empty();
        std::size_t r = 0, index = 0;
        for (const nlohmann::json& t : info["templates"]) {
            Template tm;
            tm.id = t.at("id").get<std::string>();
            tm.category = t.value("category", "");
            const auto parts = std::size_t(integer_field(t, "parts"));
            tm.poses.resize(Eigen::Index(parts), 7);
            for (std::size_t i = 0; i < parts; ++i, ++r) {
                const float* d = desc.data() + r * kDescriptorWidth;
                PartDescriptor pd;
                pd.extent = {d[0], d[1], d[2]};
                pd.spread = {d[3], d[4], d[5]};
                if (pd.extent.minCoeff() < 0 || pd.spread.minCoeff() < 0 || !(d[6] >= 1) ||
                    d[6] > float(parts) || d[6] != std::floor(d[6]) ||
                    pd.extent.maxCoeff() > 1e6f || pd.spread.maxCoeff() > 1e6f)
                    throw bad(fmt::format("template '{}': descriptor of part {} out of range",
                                          tm.id, i));
                pd.class_size = int(d[6]);
                if (lib.offsets_) {
                    pd.offset = {offsets[r * 3], offsets[r * 3 + 1], offsets[r * 3 + 2]};
                    if (pd.offset.cwiseAbs().maxCoeff() > 1e6f)
                        throw bad(
                            fmt::format("template '{}': offset of part {} out of range", tm.id, i));
                }
                tm.parts.push_back(pd);
                for (int c = 0; c < 7; ++c) tm.poses(Eigen::Index(i), c) = poses[r * 7 + c];
                if (lib.clouds_) {
                    io::PointMatrix cl(kTemplateCloudPoints, 3);
                    for (int p = 0; p < kTemplateCloudPoints; ++p)
                        for (int c = 0; c < 3; ++c)
                            cl(p, c) =
                                clouds[(r * std::size_t(kTemplateCloudPoints) + std::size_t(p)) *
                                           3 +
                                       std::size_t(c)];
                    if (cl.cwiseAbs().maxCoeff() > 1e6f)
                        throw bad(
                            fmt::format("template '{}': cloud of part {} out of range", tm.id, i));
                    tm.clouds.push_back(std::move(cl));
                }
            }
            if (!centres.empty()) {
                tm.centre = {centres[index * 3], centres[index * 3 + 1], centres[index * 3 + 2]};
                if (tm.centre.cwiseAbs().maxCoeff() > 1e6f)
                    throw bad(fmt::format("template '{}': centre out of range", tm.id));
            }
            if (!scales.empty()) {
                tm.scale = scales[index];
                if (tm.scale < 0 || tm.scale > 1e6f)
                    throw bad(fmt::format("template '{}': scale out of range", tm.id));
            }
            ++index;
            lib.templates_.push_back(std::move(tm));
        }
        return lib;
    } catch (const nlohmann::json::exception& e) {
        throw bad(e.what());
    }
}

}  // namespace partasm::model
