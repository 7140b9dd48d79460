// Ground-truth-free scores of candidate assemblies and the rules that pick one.
#include "pipeline/assembly/score.h"

#include <nanoflann.hpp>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

#include "io/error.h"

namespace partasm::pipeline {

namespace {

// One k-d tree per part over its canonical points (nanoflann), built once per kit: a posed
// part is its tree plus the rigid pose, and a query point is mapped into the part's canonical
// frame instead of moving the part's points.
using PartTree =
    nanoflann::KDTreeEigenMatrixAdaptor<io::PointMatrix, 3, nanoflann::metric_L2_Simple>;

struct Posed {
    const io::PointMatrix* canonical = nullptr;  // canonical points (the tree's data)
    const io::PointMatrix* normals = nullptr;    // canonical normals
    const PartTree* tree = nullptr;
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();  // canonical -> posed
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    Eigen::MatrixX3d points;   // all points, posed
    Eigen::Vector3d min, max;  // box of all points
    int probes = 0;            // the first `probes` rows are the probes
};

Posed pose_part(const PreparedKit& kit, const PartTree& tree, std::size_t i,
                const Eigen::Matrix<float, 1, 7>& pose, int probes) {
    const Eigen::Matrix4d m = pose_to_matrix(pose);
    Posed p;
    p.canonical = &kit.record.points[i];
    p.normals = &kit.record.normals[i];
    p.tree = &tree;
    p.r = m.topLeftCorner<3, 3>();
    p.t = m.topRightCorner<3, 1>();
    p.points = (p.canonical->cast<double>() * p.r.transpose()).rowwise() + p.t.transpose();
    p.min = p.points.colwise().minCoeff().transpose();
    p.max = p.points.colwise().maxCoeff().transpose();
    p.probes = std::min<int>(probes, int(p.canonical->rows()));
    return p;
}

struct PairResult {
    double min_squared = 1e300;
    int inside_ab = 0;  // probes of a inside b
    int inside_ba = 0;
    double deepest = 0.0;  // the deepest probe of either inside the other
};

// Probes of a inside b: behind the nearest point of b along its outward normal, by more than
// `depth`, and inside b's box. Also the minimum squared distance between the whole point sets
// (the reference's contact test), computed in the same pass over a's points, and the depth of
// the deepest probe counted inside (`deepest`, kept when larger).
// rows: how many of a's points to scan (all for the distance, a.probes for penetration only).
int count_inside(const Posed& a, const Posed& b, double depth, Eigen::Index rows,
                 double& min_squared, double& deepest) {
    int inside = 0;
    const Eigen::Matrix3d to_b = b.r.transpose();
    for (Eigen::Index k = 0; k < rows; ++k) {
        const Eigen::Vector3d p = a.points.row(k).transpose();
        const Eigen::Vector3f q = (to_b * (p - b.t)).cast<float>();  // in b's canonical frame
        Eigen::Index best = 0;
        float d = 0;
        b.tree->query(q.data(), 1, &best, &d);
        min_squared = std::min(min_squared, double(d));
        if (k >= a.probes) continue;
        const bool in_box =
            (p.array() >= b.min.array()).all() && (p.array() <= b.max.array()).all();
        if (!in_box) continue;
        const double behind =
            -double((q - b.canonical->row(best).transpose()).dot(b.normals->row(best).transpose()));
        if (behind > depth) {
            ++inside;
            deepest = std::max(deepest, behind);
        }
    }
    return inside;
}

// The minimum squared distance between the point sets of a and b: count_inside's distance pass
// (every point of a against b's tree), its probe count unused.
double min_squared_distance(const Posed& a, const Posed& b) {
    double min_squared = 1e300, deepest = 0.0;
    count_inside(a, b, 0.0, a.points.rows(), min_squared, deepest);
    return min_squared;
}

// Squared distance between the boxes of a and b (0 when they overlap): a lower bound of their
// point sets' distance.
double box_squared_distance(const Posed& a, const Posed& b) {
    return (a.min - b.max).cwiseMax(b.min - a.max).cwiseMax(0.0).squaredNorm();
}

int find_root(std::vector<int>& parent, int x) {
    while (parent[std::size_t(x)] != x)
        x = parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
    return x;
}

}  // namespace

namespace {

using Trees = std::vector<std::unique_ptr<PartTree>>;

Trees build_trees(const PreparedKit& kit) {
    const std::size_t n = kit.part_count();
    Trees trees(n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        trees[i] = std::make_unique<PartTree>(3, std::cref(kit.record.points[i]), 16);
    });
    return trees;
}

AssemblyScore score_with_trees(const PreparedKit& kit, const Trees& trees,
                               const io::PoseMatrix& poses, const SelectionOptions& options) {
    const std::size_t n = kit.part_count();
    PARTASM_ASSERT(std::size_t(poses.rows()) == n, "score_assembly: one pose per part");
    PARTASM_ASSERT(kit.record.normals.size() == n, "score_assembly: the kit needs normals");
    std::vector<Posed> posed(n);
    for (std::size_t i = 0; i < n; ++i)
        posed[i] = pose_part(kit, *trees[i], i, poses.row(Eigen::Index(i)), options.probe_points);

    const double reach = std::sqrt(options.contact_threshold);
    std::vector<std::pair<int, int>> pairs;
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            const Eigen::Vector3d gap =
                (posed[i].min - posed[j].max).cwiseMax(posed[j].min - posed[i].max).cwiseMax(0.0);
            if (gap.maxCoeff() <= reach) pairs.emplace_back(int(i), int(j));
        }
    std::vector<PairResult> results(pairs.size());
    tbb::parallel_for(std::size_t(0), pairs.size(), [&](std::size_t k) {
        const Posed& a = posed[std::size_t(pairs[k].first)];
        const Posed& b = posed[std::size_t(pairs[k].second)];
        PairResult& r = results[k];
        r.inside_ab = count_inside(a, b, options.penetration_depth, a.points.rows(), r.min_squared,
                                   r.deepest);
        r.inside_ba =
            count_inside(b, a, options.penetration_depth, b.probes, r.min_squared, r.deepest);
    });

    AssemblyScore s;
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    std::vector<int> inside_of(n, 0);
    // Each part's squared distance to its nearest other part, first from the pairs near enough
    // to have been measured.
    std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        const auto [i, j] = pairs[k];
        const PairResult& r = results[k];
        nearest[std::size_t(i)] = std::min(nearest[std::size_t(i)], r.min_squared);
        nearest[std::size_t(j)] = std::min(nearest[std::size_t(j)], r.min_squared);
        s.max_penetration = std::max(s.max_penetration, r.deepest);
        if (r.min_squared < options.contact_threshold) {
            ++s.contact_pairs;
            parent[std::size_t(find_root(parent, i))] = find_root(parent, j);
        }
        if (r.inside_ab > options.penetration_fraction * posed[std::size_t(i)].probes ||
            r.inside_ba > options.penetration_fraction * posed[std::size_t(j)].probes)
            ++s.penetrating_pairs;
        inside_of[std::size_t(i)] = std::max(inside_of[std::size_t(i)], r.inside_ab);
        inside_of[std::size_t(j)] = std::max(inside_of[std::size_t(j)], r.inside_ba);
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (find_root(parent, int(i)) == int(i)) ++s.components;
        s.inside_fraction += posed[i].probes > 0 ? double(inside_of[i]) / posed[i].probes : 0.0;
    }
    s.inside_fraction /= double(std::max<std::size_t>(1, n));

    // Gaps: a part farther than the contact reach from every other (none of its pairs above was
    // near) is measured against the others in the order of their boxes' distance, until the next
    // box lies beyond the nearest part found.
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        if (n < 2 || nearest[i] < options.contact_threshold) return;
        std::vector<std::pair<double, std::size_t>> order;
        for (std::size_t j = 0; j < n; ++j)
            if (j != i) order.emplace_back(box_squared_distance(posed[i], posed[j]), j);
        std::sort(order.begin(), order.end());
        for (const auto& [box, j] : order) {
            if (box >= nearest[i]) break;
            nearest[i] = std::min(nearest[i], min_squared_distance(posed[i], posed[j]));
        }
    });
    if (n >= 2) {
        for (std::size_t i = 0; i < n; ++i) {
            const double gap = std::sqrt(nearest[i]);
            s.mean_gap += gap;
            s.max_gap = std::max(s.max_gap, gap);
        }
        s.mean_gap /= double(n);
    }

    // Mirror asymmetry: furniture is left-right symmetric about the plane x = 0 of the
    // normalized object space (+Y up, front +Z). Mean squared distance from each part's first
    // probe points, reflected, to the nearest point of the whole assembled shape (all points, so
    // that the sampling spacing adds little).
    const Eigen::Index m = std::max(1, options.symmetry_points);
    Eigen::Index total = 0;
    for (const Posed& p : posed) total += p.points.rows();
    Eigen::MatrixX3d cloud(total, 3);
    Eigen::Index row = 0;
    for (const Posed& p : posed) {
        cloud.middleRows(row, p.points.rows()) = p.points;
        row += p.points.rows();
    }
    if (total > 0) {
        using CloudTree =
            nanoflann::KDTreeEigenMatrixAdaptor<Eigen::MatrixX3d, 3, nanoflann::metric_L2_Simple>;
        const CloudTree tree(3, std::cref(cloud), 16);
        double sum = 0;
        Eigen::Index queries = 0;
        for (const Posed& p : posed)
            for (Eigen::Index k = 0; k < std::min(m, p.points.rows()); ++k, ++queries) {
                const Eigen::Vector3d q(-p.points(k, 0), p.points(k, 1), p.points(k, 2));
                Eigen::Index best = 0;
                double d = 0;
                tree.index->knnSearch(q.data(), 1, &best, &d);
                sum += d;
            }
        s.asymmetry = queries ? sum / double(queries) : 0.0;
    }
    return s;
}

// Mean squared distance from the first `m` points of part i under pose a to part i's whole
// cloud under pose b (nearest points from the part's tree, queried in its canonical frame);
// b_inv is b's inverse.
double directed_mean(const io::PointMatrix& cloud, const PartTree& tree, const Eigen::Matrix4d& a,
                     const Eigen::Matrix4d& b_inv, Eigen::Index m) {
    // x -> b^-1 a x: from the canonical frame, through a, back into the canonical frame of b.
    const Eigen::Matrix4d rel = b_inv * a;
    const Eigen::Matrix3d r = rel.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = rel.topRightCorner<3, 1>();
    double sum = 0;
    for (Eigen::Index k = 0; k < m; ++k) {
        const Eigen::Vector3f q = (r * cloud.row(k).transpose().cast<double>() + t).cast<float>();
        Eigen::Index best = 0;
        float d = 0;
        tree.query(q.data(), 1, &best, &d);
        sum += d;
    }
    return m > 0 ? sum / double(m) : 0.0;
}

// agree[i][s]: how many other candidates agree with candidate s on part i.
std::vector<std::vector<int>> part_agreement(const PreparedKit& kit, const Trees& trees,
                                             const std::vector<io::PoseMatrix>& candidates,
                                             const SelectionOptions& options) {
    const std::size_t K = candidates.size(), n = kit.part_count();
    // matrices[s][i]: candidate s's pose of part i (canonical -> normalized object space).
    std::vector<std::vector<Eigen::Matrix4d>> matrices(K, std::vector<Eigen::Matrix4d>(n)),
        inverses = matrices;
    for (std::size_t s = 0; s < K; ++s)
        for (std::size_t i = 0; i < n; ++i) {
            matrices[s][i] = pose_to_matrix(candidates[s].row(Eigen::Index(i)));
            inverses[s][i] = matrices[s][i].inverse();
        }
    const std::vector<int>& eq = kit.record.equivalence;
    std::vector<std::vector<int>> agree(n, std::vector<int>(K, 0));
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        const io::PointMatrix& cloud = kit.record.points[i];
        const Eigen::Index m = std::min<Eigen::Index>(options.agreement_points, cloud.rows());
        std::vector<std::size_t>
            cls;  // part i's class: the places another candidate may have put it
        for (std::size_t j = 0; j < n; ++j)
            if (j == i || (eq.size() == n && eq[i] >= 0 && eq[j] == eq[i])) cls.push_back(j);
        for (std::size_t s = 0; s < K; ++s)
            for (std::size_t t = 0; t < K; ++t) {
                if (t == s) continue;
                for (std::size_t j : cls) {
                    const double cd =
                        directed_mean(cloud, *trees[i], matrices[s][i], inverses[t][j], m) +
                        directed_mean(cloud, *trees[i], matrices[t][j], inverses[s][i], m);
                    if (cd < options.agreement_threshold) {
                        ++agree[i][s];
                        break;
                    }
                }
            }
    });
    return agree;
}

}  // namespace

AssemblyScore score_assembly(const PreparedKit& kit, const io::PoseMatrix& poses,
                             const SelectionOptions& options) {
    return score_with_trees(kit, build_trees(kit), poses, options);
}

std::vector<AssemblyScore> score_candidates(const PreparedKit& kit,
                                            const std::vector<io::PoseMatrix>& candidates,
                                            const SelectionOptions& options, bool agreement) {
    const Trees trees = build_trees(kit);
    std::vector<AssemblyScore> scores;
    scores.reserve(candidates.size());
    for (const io::PoseMatrix& c : candidates)
        scores.push_back(score_with_trees(kit, trees, c, options));
    const std::size_t K = candidates.size(), n = kit.part_count();
    if (!agreement || K < 2 || n == 0) return scores;

    const std::vector<std::vector<int>> agree = part_agreement(kit, trees, candidates, options);
    for (std::size_t s = 0; s < K; ++s) {
        int total = 0;
        for (std::size_t i = 0; i < n; ++i) total += agree[i][s];
        scores[s].agreement = double(total) / double(n * (K - 1));
    }
    return scores;
}

bool better_assembly(const AssemblyScore& a, const AssemblyScore& b, SelectionRule rule) {
    switch (rule) {
        case SelectionRule::consensus:
            if (a.agreement != b.agreement) return a.agreement > b.agreement;
            return a.defects() < b.defects();
        case SelectionRule::symmetry: return a.asymmetry < b.asymmetry;
        case SelectionRule::defects_only: return a.defects() < b.defects();
        case SelectionRule::defects_then_contacts:
            if (a.defects() != b.defects()) return a.defects() < b.defects();
            if (a.contact_pairs != b.contact_pairs) return a.contact_pairs > b.contact_pairs;
            return a.inside_fraction < b.inside_fraction;
    }
    return false;
}

int select_assembly(const std::vector<AssemblyScore>& scores, SelectionRule rule,
                    const SelectionOptions& options) {
    if (scores.empty()) return 0;
    if (rule == SelectionRule::symmetry) {
        // Candidate 0 (zero noise) stays unless another is clearly more symmetric: lower
        // log(asymmetry + floor) by more than the margin.
        const auto key = [&](const AssemblyScore& s) {
            return std::log(s.asymmetry + options.symmetry_floor);
        };
        int best = 0;
        double best_key = key(scores[0]) - options.symmetry_margin;
        for (std::size_t k = 1; k < scores.size(); ++k)
            if (key(scores[k]) < best_key) best = int(k), best_key = key(scores[k]);
        return best;
    }
    int best = 0;
    for (std::size_t k = 1; k < scores.size(); ++k)
        if (better_assembly(scores[k], scores[std::size_t(best)], rule)) best = int(k);
    return best;
}

const char* to_string(SelectionRule rule) {
    switch (rule) {
        case SelectionRule::defects_only: return "defects";
        case SelectionRule::defects_then_contacts: return "contacts";
        case SelectionRule::consensus: return "consensus";
        case SelectionRule::symmetry: return "symmetry";
    }
    return "?";
}

SelectionRule parse_selection_rule(const std::string& name) {
    for (SelectionRule r : all_selection_rules())
        if (name == to_string(r)) return r;
    throw Error(ErrorKind::usage,
                "unknown selection rule '" + name + "' (defects, contacts, consensus, symmetry)");
}

std::vector<SelectionRule> all_selection_rules() {
    return {SelectionRule::symmetry, SelectionRule::defects_only,
            SelectionRule::defects_then_contacts, SelectionRule::consensus};
}

}  // namespace partasm::pipeline
