// Template retrieval as a Predictor (model/engine/retrieval.h).
#include "model/engine/retrieval.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/parallel_for.h>

// GCC 12 reads Eigen::umeyama's packet load of its 3-float mean as out of bounds (-Warray-bounds,
// a false positive inside Eigen/src/Geometry/Umeyama.h): that warning off for Eigen's geometry
// code only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif
#include <Eigen/Geometry>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include "io/error.h"
#include "pipeline/geometry/cloud_chamfer.h"
#include "pipeline/geometry/mirror_completion.h"

namespace partasm::model {

namespace {

// The category a shape draws its templates from ("" : every template), PredictOptions::category
// and own_category.
std::string drawn_category(const TemplateLibrary& lib, const io::ShapeRecord& r,
                           const PredictOptions& o) {
    if (!o.category.empty()) return o.category;
    return o.own_category && !r.category.empty() && lib.has_category(r.category) ? r.category
                                                                                 : std::string();
}

// A kit meets no template when its own was the only one of its category and is left out, or
// when it has no category and every category of the library is request-only (`partasm
// templates` refuses to write such a library; one edited by hand gets this).
[[noreturn]] void throw_no_template(const TemplateLibrary& lib, const io::ShapeRecord& r,
                                    const std::string& category) {
    if (!category.empty())
        throw Error(ErrorKind::usage,
                    fmt::format("retrieval: {}: its own template is the library's only one of "
                                "category '{}', and it is left out",
                                r.shape_id, category));
    throw Error(ErrorKind::usage,
                fmt::format("retrieval: every template of the library competes only for its own "
                            "category ({}): name the kit's category (--category)",
                            fmt::join(lib.options().request_only, ", ")));
}

Eigen::Matrix3f rotation_of(const io::PoseMatrix& poses, Eigen::Index i) {
    return Eigen::Quaternionf(poses(i, 3), poses(i, 4), poses(i, 5), poses(i, 6))
        .normalized()
        .toRotationMatrix();
}

// The first `points` canonical points of each part of `r`, posed by `poses`.
std::vector<Eigen::MatrixX3f> posed_clouds(const io::ShapeRecord& r, const io::PoseMatrix& poses,
                                           Eigen::Index points) {
    std::vector<Eigen::MatrixX3f> clouds(r.part_count());
    for (std::size_t i = 0; i < r.part_count(); ++i) {
        const auto e = Eigen::Index(i);
        const Eigen::Index n = std::min(points, r.points[i].rows());
        clouds[i] = r.points[i].topRows(n) * rotation_of(poses, e).transpose();
        clouds[i].rowwise() += poses.row(e).head<3>();
    }
    return clouds;
}

// Of `count` candidates (best first) whose poses `lent(c)` gives, the indices of the `wanted`
// samples to keep (RetrievalOptions::distinct_samples): in order, each one that places some kit
// part farther than `tau` (Chamfer of its first kTemplateCloudPoints points) from where every
// kept one places that part and each part of its class; then those passed over, in order, while
// fewer than `wanted` are kept. The first is always kept; `lent` is asked only for the
// candidates looked at.
std::vector<std::size_t> distinct_samples(
    const io::ShapeRecord& r, std::size_t count,
    const std::function<const io::PoseMatrix&(std::size_t)>& lent, std::size_t wanted, double tau) {
    std::vector<std::vector<Eigen::MatrixX3f>> clouds(count);
    const std::size_t q = r.part_count();
    const auto alike = [&](std::size_t a, std::size_t b) {  // every part placed alike
        for (std::size_t i = 0; i < q; ++i) {
            bool found = false;
            for (std::size_t j = 0; j < q && !found; ++j)
                found = r.equivalence[i] == r.equivalence[j] &&
                        pipeline::cloud_chamfer(clouds[a][i], clouds[b][j]) < tau;
            if (!found) return false;
        }
        return true;
    };
    std::vector<std::size_t> kept, passed;
    for (std::size_t c = 0; c < count && kept.size() < wanted; ++c) {
        clouds[c] = posed_clouds(r, lent(c), kTemplateCloudPoints);
        const bool adds =
            std::none_of(kept.begin(), kept.end(), [&](std::size_t k) { return alike(c, k); });
        (adds ? kept : passed).push_back(c);
    }
    for (std::size_t c : passed)
        if (kept.size() < wanted) kept.push_back(c);
    return kept;
}

// RetrievalOptions::cover_categories_from: the first `from` entries of `order` (indices into
// `best`), then the cheapest template (by match cost) of each category of the library that those
// do not hold, cheapest first, appended to `best`, then the rest of `order`; `wanted` at most.
std::vector<std::size_t> cover_categories(const TemplateLibrary& lib,
                                          const std::vector<PartDescriptor>& parts,
                                          std::optional<std::size_t> exclude, double kit_scale,
                                          std::size_t from, std::size_t wanted,
                                          std::vector<TemplateMatch>& best,
                                          const std::vector<std::size_t>& order) {
    const std::size_t head = std::min(from, order.size());
    std::vector<std::string> held;
    for (std::size_t k = 0; k < head; ++k)
        held.push_back(lib.templates()[best[order[k]].template_index].category);
    std::vector<TemplateMatch> others;
    for (const std::string& c : lib.categories()) {
        if (std::find(held.begin(), held.end(), c) != held.end()) continue;
        std::vector<TemplateMatch> b = lib.best(parts, 1, c, exclude, kit_scale);
        if (!b.empty()) others.push_back(std::move(b.front()));
    }
    std::stable_sort(
        others.begin(), others.end(),
        [](const TemplateMatch& a, const TemplateMatch& b) { return a.cost < b.cost; });
    std::vector<std::size_t> out(order.begin(), order.begin() + std::ptrdiff_t(head));
    for (TemplateMatch& m : others) {
        if (out.size() >= wanted) break;
        best.push_back(std::move(m));
        out.push_back(best.size() - 1);
    }
    for (std::size_t k = head; k < order.size() && out.size() < wanted; ++k)
        out.push_back(order[k]);
    return out;
}

// The shape's scale in metres, or 0 when unknown (PredictOptions::metres_per_unit).
double kit_scale(const io::ShapeRecord& r, const PredictOptions& o) {
    const double s = r.scale * o.metres_per_unit;
    return std::isfinite(s) && s > 0 ? s : 0.0;
}

// The shape's own template when it is left out (PredictOptions::leave_out_dataset).
std::optional<std::size_t> left_out(const TemplateLibrary& lib, const io::ShapeRecord& r,
                                    const PredictOptions& o) {
    if (o.leave_out_dataset.empty()) return std::nullopt;
    return lib.template_of(r.shape_id, o.leave_out_dataset);
}

}  // namespace

// ---- RetrievalPredictor ------------------------------------------------------------------------

RetrievalPredictor::RetrievalPredictor(TemplateLibrary library, nlohmann::json info)
    : library_(std::move(library)), info_(std::move(info)) {
    config_.points = library_.points();
    config_.max_parts = int(std::clamp<std::size_t>(library_.max_parts(), 1, 256));
    config_.noise_dim = 0;
    if (info_.is_null())
        info_ = {{"format", kTemplatesFormat}, {"templates", library_.templates().size()}};
}

void RetrievalPredictor::check_category(const std::string& category) const {
    if (category.empty() || library_.has_category(category)) return;
    std::string have;
    for (const std::string& c : library_.categories())
        if (!c.empty()) have += (have.empty() ? "" : ", ") + c;
    throw Error(ErrorKind::usage,
                fmt::format("category '{}': the template library holds none (it has {})", category,
                            have.empty() ? "no categories" : have));
}

std::shared_ptr<RetrievalPredictor> RetrievalPredictor::load(const std::string& path) {
    TemplateLibrary lib = TemplateLibrary::load(path);
    // info() is for reports: what model.json says of the library, without its template list.
    nlohmann::json info = {{"format", kTemplatesFormat},
                           {"format_version", 1},
                           {"points", lib.points()},
                           {"options", to_json(lib.options())},
                           {"dataset", lib.dataset()},
                           {"template_count", lib.templates().size()}};
    return std::make_shared<RetrievalPredictor>(std::move(lib), std::move(info));
}

std::vector<ShapePrediction> RetrievalPredictor::predict(
    const std::vector<const io::ShapeRecord*>& shapes, const PredictOptions& options) const {
    if (options.samples < 1) throw Error(ErrorKind::usage, "retrieval: samples must be >= 1");
    check_category(options.category);
    for (const io::ShapeRecord* r : shapes) {
        if (r->part_count() == 0)
            throw Error(ErrorKind::format, fmt::format("{}: no parts", r->shape_id));
        if (r->points_per_part() < std::size_t(library_.points()))
            throw Error(ErrorKind::format,
                        fmt::format("{}: {} points per part, the template library reads {}",
                                    r->shape_id, r->points_per_part(), library_.points()));
    }
    std::vector<ShapePrediction> out(shapes.size());
    tbb::parallel_for(std::size_t(0), shapes.size(), [&](std::size_t s) {
        const std::vector<PartDescriptor> parts = describe_parts(*shapes[s], library_.points());
        const std::string category = drawn_category(library_, *shapes[s], options);
        const double shape_weight = library_.has_clouds() ? library_.options().shape_weight : 0.0;
        const std::size_t wanted = std::size_t(options.samples);
        const double distinct = library_.options().distinct_samples;
        // Distinct samples are drawn from a pool of the cheapest (RetrievalOptions).
        const std::size_t drawn = distinct > 0 && wanted > 1 ? kDistinctPool * wanted : wanted;
        std::vector<TemplateMatch> best =
            library_.best(parts, shape_weight > 0 ? std::max(drawn, kShapeRerank) : drawn, category,
                          left_out(library_, *shapes[s], options), kit_scale(*shapes[s], options));
        if (best.empty()) throw_no_template(library_, *shapes[s], category);
        // A property of the kit, the same for every sample: even its cheapest template is unlike
        // it.
        const bool unlike =
            best.front().cost >= library_.options().unlike_cost * double(parts.size());
        if (shape_weight > 0) {  // the cheapest again, with the parts' shapes (RetrievalOptions)
            std::vector<std::pair<double, std::size_t>> rank;
            for (std::size_t c = 0; c < std::min(best.size(), kShapeRerank); ++c)
                rank.push_back({best[c].cost +
                                    library_.held_back(best[c].template_index, parts.size(),
                                                       category) +
                                    shape_weight * library_.shape_distance(*shapes[s], best[c]),
                                c});
            std::stable_sort(rank.begin(), rank.end(), [](const auto& a, const auto& b) {
                return a.first < b.first;
            });
            std::vector<TemplateMatch> ranked;  // the reranked, then the rest in cost order
            for (const auto& entry : rank) ranked.push_back(std::move(best[entry.second]));
            for (std::size_t c = rank.size(); c < best.size(); ++c)
                ranked.push_back(std::move(best[c]));
            best = std::move(ranked);
        }
        // The lent poses (stretched, centred, turned), made for the candidates looked at only.
        std::vector<std::optional<io::PoseMatrix>> lent(std::min(best.size(), drawn));
        const auto lent_poses = [&](std::size_t c) -> const io::PoseMatrix& {
            if (!lent[c]) lent[c] = library_.centred_poses(*shapes[s], parts, best[c]);
            return *lent[c];
        };
        std::vector<std::size_t> order(lent.size());
        for (std::size_t c = 0; c < order.size(); ++c) order[c] = c;
        if (drawn > wanted)
            order = distinct_samples(*shapes[s], lent.size(), lent_poses, wanted, distinct);
        const std::size_t cover = std::size_t(library_.options().cover_categories_from);
        if (cover > 0 && wanted > cover && category.empty()) {
            order = cover_categories(library_, parts, left_out(library_, *shapes[s], options),
                                     kit_scale(*shapes[s], options), cover, wanted, best, order);
            lent.resize(best.size());
        }
        for (int k = 0; k < options.samples; ++k) {
            // Fewer templates than samples: the last one repeats.
            const std::size_t c = order[std::min<std::size_t>(std::size_t(k), order.size() - 1)];
            const TemplateLibrary::Template& t = library_.templates()[best[c].template_index];
            out[s].poses.push_back({lent_poses(c)});
            out[s].sources.push_back({t.id, t.category, best[c].cost, unlike});
        }
    });
    return out;
}

namespace {

// The rigid motion (rotation + translation, no scale) taking the template-posed clouds of the
// placed parts onto their known poses (Umeyama / Kabsch on corresponding points), and the mean
// squared distance left.
struct Alignment {
    Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
    Eigen::Vector3f translation = Eigen::Vector3f::Zero();
    double residual = 0.0;
};

Alignment align_to_placed(const io::ShapeRecord& r, const std::vector<bool>& placed,
                          const io::PoseMatrix& lent, int points) {
    constexpr Eigen::Index kPointsPerPart = 64;
    std::vector<Eigen::Vector3f> src, dst;
    for (std::size_t i = 0; i < r.part_count(); ++i) {
        if (!placed[i]) continue;
        const auto e = Eigen::Index(i);
        const Eigen::Matrix3f rs = rotation_of(lent, e), rd = rotation_of(r.poses, e);
        const Eigen::Vector3f ts = lent.row(e).head<3>().transpose(),
                              td = r.poses.row(e).head<3>().transpose();
        const io::PointMatrix& c = r.points[i];
        const Eigen::Index n = std::min<Eigen::Index>({kPointsPerPart, c.rows(), Eigen::Index(points)});
        for (Eigen::Index k = 0; k < n; ++k) {
            const Eigen::Vector3f x = c.row(k).transpose();
            src.push_back(rs * x + ts);
            dst.push_back(rd * x + td);
        }
    }
    Alignment a;
    if (src.empty()) return a;
    Eigen::Matrix3Xf S(3, Eigen::Index(src.size())), D(3, Eigen::Index(dst.size()));
    for (std::size_t k = 0; k < src.size(); ++k) {
        S.col(Eigen::Index(k)) = src[k];
        D.col(Eigen::Index(k)) = dst[k];
    }
    const Eigen::Matrix4f m = Eigen::umeyama(S, D, false);
    a.rotation = m.topLeftCorner<3, 3>();
    a.translation = m.topRightCorner<3, 1>();
    a.residual = double(((a.rotation * S).colwise() + a.translation - D).squaredNorm()) /
                 double(src.size());
    return a;
}

// What pairing kit part i with template part j adds in in-process assembly (row-major, kit
// parts x template parts): for a placed part, kPlacedPositionWeight times the distance from where
// it is to where the aligned template puts part j; nothing for the parts to place.
std::vector<double> placed_pair_costs(const io::ShapeRecord& r, const std::vector<bool>& placed,
                                      const TemplateLibrary::Template& t, const Alignment& fit) {
    const std::size_t q = r.part_count(), p = t.parts.size();
    std::vector<double> extra(q * p, 0.0);
    for (std::size_t j = 0; j < p; ++j) {
        const Eigen::Vector3f at =
            fit.rotation * t.poses.row(Eigen::Index(j)).head<3>().transpose() + fit.translation;
        for (std::size_t i = 0; i < q; ++i)
            if (placed[i])
                extra[i * p + j] =
                    kPlacedPositionWeight *
                    double((at - r.poses.row(Eigen::Index(i)).head<3>().transpose()).norm());
    }
    return extra;
}

// How far the moved template misplaces the parts the parts to place stand against: for each part
// to place, the placed part nearest to it in the template's layout `lent` (closest points of
// their first kNeighbourPoints canonical points), and the distance from where the fit `fit`
// moves that part to where it is; the mean over the parts to place (0 when none is placed). A
// template may fit the placed parts as a whole and still stand a part to place against a
// neighbour it misplaces.
double neighbour_misfit(const io::ShapeRecord& r, const std::vector<bool>& placed,
                        const io::PoseMatrix& lent, const Alignment& fit) {
    constexpr Eigen::Index kNeighbourPoints = 32;
    const std::vector<Eigen::MatrixX3f> clouds = posed_clouds(r, lent, kNeighbourPoints);
    // The clouds' boxes: a placed part whose box lies farther than the nearest part found so far
    // cannot be nearer (the same choice as comparing every pair, in a fraction of the time).
    std::vector<Eigen::AlignedBox3f> boxes(r.part_count());
    for (std::size_t i = 0; i < r.part_count(); ++i)
        for (Eigen::Index a = 0; a < clouds[i].rows(); ++a)
            boxes[i].extend(Eigen::Vector3f(clouds[i].row(a).transpose()));
    double sum = 0;
    int counted = 0;
    for (std::size_t u = 0; u < r.part_count(); ++u) {
        if (placed[u] || clouds[u].rows() == 0) continue;
        // Nearest boxes first; on equal distances the lower index, as in index order.
        std::vector<std::pair<float, std::size_t>> order;
        for (std::size_t j = 0; j < r.part_count(); ++j)
            if (placed[j] && clouds[j].rows() > 0)
                order.push_back({boxes[u].squaredExteriorDistance(boxes[j]), j});
        std::sort(order.begin(), order.end());
        float nearest = std::numeric_limits<float>::infinity();
        std::size_t at = u;
        for (const auto& [bound, j] : order) {
            if (bound > nearest * (1.0f + 1e-5f)) break;
            const float d = pipeline::cloud_gap_squared(clouds[u], clouds[j]);
            if (d < nearest || (d == nearest && j < at)) nearest = d, at = j;
        }
        if (at == u) continue;
        const auto e = Eigen::Index(at);
        const Eigen::Vector3f moved =
            fit.rotation * lent.row(e).head<3>().transpose() + fit.translation;
        sum += (moved - r.poses.row(e).head<3>().transpose()).norm();
        ++counted;
    }
    return counted ? sum / counted : 0.0;
}

// Whether some part to place lies farther than `gap` (normalized units, closest points of their
// first kFloatPoints canonical points) from every other part of the kit posed by `poses`.
bool leaves_part_floating(const io::ShapeRecord& r, const std::vector<bool>& placed,
                          const io::PoseMatrix& poses, double gap) {
    constexpr Eigen::Index kFloatPoints = 64;
    const std::vector<Eigen::MatrixX3f> clouds = posed_clouds(r, poses, kFloatPoints);
    const float limit = float(gap * gap);
    for (std::size_t u = 0; u < r.part_count(); ++u) {
        if (placed[u] || clouds[u].rows() == 0) continue;
        bool touches = false;
        for (std::size_t j = 0; j < r.part_count() && !touches; ++j)
            touches = j != u && pipeline::cloud_gap_squared(clouds[u], clouds[j]) <= limit;
        if (!touches) return true;
    }
    return false;
}

// Where the moved template puts the parts to place, spaced as the placed parts are
// (kPlacedScaleMinSpread): along each axis of the moved template, the least-squares scale taking
// the template's placed positions (after the fit) to the true ones about their means.
struct PlacedSpacing {
    Eigen::Vector3f scale = Eigen::Vector3f::Ones();
    Eigen::Vector3f from = Eigen::Vector3f::Zero(), to = Eigen::Vector3f::Zero();  // the means

    // Where a part the moved template puts at `moved` goes (`axes`: the moved template's).
    Eigen::Vector3f place(const Eigen::Vector3f& moved, const Eigen::Matrix3f& axes) const {
        return to + axes * scale.cwiseProduct(axes.transpose() * (moved - from));
    }
};

PlacedSpacing placed_spacing(const io::ShapeRecord& r, const std::vector<bool>& placed,
                             const io::PoseMatrix& lent, const Alignment& fit) {
    std::vector<Eigen::Vector3f> a, b;
    for (std::size_t i = 0; i < r.part_count(); ++i) {
        if (!placed[i]) continue;
        const auto e = Eigen::Index(i);
        a.push_back(fit.rotation * lent.row(e).head<3>().transpose() + fit.translation);
        b.push_back(r.poses.row(e).head<3>().transpose());
    }
    PlacedSpacing sp;
    if (a.size() < 2) return sp;
    for (std::size_t k = 0; k < a.size(); ++k) {
        sp.from += a[k];
        sp.to += b[k];
    }
    sp.from /= float(a.size());
    sp.to /= float(a.size());
    for (int axis = 0; axis < 3; ++axis) {
        const Eigen::Vector3f u = fit.rotation.col(axis);
        double num = 0, den = 0;
        for (std::size_t k = 0; k < a.size(); ++k) {
            const double x = u.dot(a[k] - sp.from), y = u.dot(b[k] - sp.to);
            num += x * y;
            den += x * x;
        }
        if (den > kPlacedScaleMinSpread * kPlacedScaleMinSpread * double(a.size()))
            sp.scale[axis] = float(std::clamp(num / den, 1.0 / kStretchLimit, kStretchLimit));
    }
    return sp;
}

}  // namespace

std::vector<std::vector<io::PoseMatrix>> RetrievalPredictor::predict_inprocess(
    const std::vector<const io::ShapeRecord*>& shapes,
    const std::vector<std::vector<bool>>& placed, const PredictOptions& options) const {
    check_placed_masks(shapes, placed);
    if (options.samples < 1) throw Error(ErrorKind::usage, "retrieval: samples must be >= 1");
    check_category(options.category);
    std::vector<std::vector<io::PoseMatrix>> out(shapes.size());
    tbb::parallel_for(std::size_t(0), shapes.size(), [&](std::size_t s) {
        const io::ShapeRecord& r = *shapes[s];
        const std::vector<PartDescriptor> parts = describe_parts(r, library_.points());
        // The kRerank cheapest templates, each moved onto the placed parts; the ones the placed
        // parts fit best, their match cost counted too, come first.
        const std::size_t keep = std::max<std::size_t>(std::size_t(options.samples), kInprocessRerank);
        struct Candidate {
            io::PoseMatrix poses;
            Alignment fit;
            double cost;
            double neighbour = 0.0;  // neighbour_misfit()
        };
        std::vector<Candidate> cands;
        const double neighbour_weight = library_.options().inprocess_neighbour_weight;
        const std::string category = drawn_category(library_, r, options);
        const std::vector<TemplateMatch> best = library_.best(
            parts, keep, category, left_out(library_, r, options), kit_scale(r, options));
        if (best.empty()) throw_no_template(library_, r, category);
        for (const TemplateMatch& m : best) {
            TemplateMatch paired = m;
            Candidate c{library_.stretched_poses(parts, m), {}, m.cost};
            c.fit = align_to_placed(r, placed[s], c.poses, library_.points());
            // Paired again by where the placed parts are: the descriptors cannot tell a left
            // part from its mirror twin on the right, the placed parts' positions can.
            for (int round = 0; round < kInprocessRepairRounds; ++round) {
                const std::vector<double> extra =
                    placed_pair_costs(r, placed[s], library_.templates()[m.template_index], c.fit);
                const TemplateMatch again = library_.match(parts, m.template_index, extra);
                if (again.assignment == paired.assignment) break;
                paired.assignment = again.assignment;
                c.poses = library_.stretched_poses(parts, paired);
                c.fit = align_to_placed(r, placed[s], c.poses, library_.points());
            }
            if (neighbour_weight > 0) c.neighbour = neighbour_misfit(r, placed[s], c.poses, c.fit);
            cands.push_back(std::move(c));
        }
        // Ranked by the fit plus the match cost per kit part and the neighbours' misfit
        // (RetrievalOptions), cost on ties.
        const double per_part = library_.options().inprocess_cost_weight / double(parts.size());
        std::stable_sort(cands.begin(), cands.end(), [&](const Candidate& a, const Candidate& b) {
            const double ka = a.fit.residual + per_part * a.cost + neighbour_weight * a.neighbour,
                         kb = b.fit.residual + per_part * b.cost + neighbour_weight * b.neighbour;
            return ka != kb ? ka < kb : a.cost < b.cost;
        });
        // A candidate's poses of the kit: the placed parts where they are, the others where the
        // moved template puts them, spaced, then into their placed twins' mirror slots.
        auto poses_of = [&](const Candidate& c) {
            io::PoseMatrix poses = r.poses;  // placed rows stay
            const Eigen::Quaternionf g(c.fit.rotation);
            const PlacedSpacing spacing = placed_spacing(r, placed[s], c.poses, c.fit);
            for (std::size_t i = 0; i < r.part_count(); ++i) {
                if (placed[s][i]) continue;
                const auto e = Eigen::Index(i);
                Eigen::Quaternionf q = (g * Eigen::Quaternionf(c.poses(e, 3), c.poses(e, 4),
                                                               c.poses(e, 5), c.poses(e, 6)))
                                           .normalized();
                if (q.w() < 0) q.coeffs() = -q.coeffs();
                const Eigen::Vector3f t = spacing.place(
                    c.fit.rotation * c.poses.row(e).head<3>().transpose() + c.fit.translation,
                    c.fit.rotation);
                poses.row(e) << t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z();
            }
            // The kit's own placed twins say where their missing twins stand.
            if (library_.options().mirror > 0) {
                pipeline::MirrorCompletionOptions mirror;
                mirror.tolerance = library_.options().mirror;
                mirror.min_support = library_.options().mirror_support;
                pipeline::complete_by_mirror(r, placed[s], poses, mirror);
            }
            return poses;
        };
        std::vector<io::PoseMatrix> ranked;
        // Of the kInprocessFloatWindow best, those that leave a part floating go behind the
        // others (RetrievalOptions::inprocess_float_gap).
        if (const double gap = library_.options().inprocess_float_gap; gap > 0) {
            const std::size_t w = std::min(cands.size(), kInprocessFloatWindow);
            std::vector<io::PoseMatrix> touching, floating;
            for (std::size_t k = 0; k < w; ++k) {
                io::PoseMatrix poses = poses_of(cands[k]);
                (leaves_part_floating(r, placed[s], poses, gap) ? floating : touching)
                    .push_back(std::move(poses));
            }
            for (io::PoseMatrix& p : touching) ranked.push_back(std::move(p));
            for (io::PoseMatrix& p : floating) ranked.push_back(std::move(p));
        }
        for (int k = 0; k < options.samples; ++k) {
            const std::size_t at = std::min<std::size_t>(std::size_t(k), cands.size() - 1);
            io::PoseMatrix poses = at < ranked.size() ? ranked[at] : poses_of(cands[at]);
            out[s].push_back(std::move(poses));
        }
    });
    return out;
}

}  // namespace partasm::model
