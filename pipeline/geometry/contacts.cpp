// Contacts between parts (docs/geometry.md, "Contacts").
//
// The reference thresholds the minimum squared distance between two parts' point sets. Here
// the probe points of one part are measured against the other part's triangles in a CGAL AABB
// tree (point-to-surface, so it does not depend on how densely the other part is sampled),
// both ways, and the closest pair found is refined by alternating closest-point projections
// onto the two surfaces (each step can only shorten the distance).
#include "pipeline/geometry/contacts.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <tbb/parallel_for.h>

#include <Eigen/LU>
#include <algorithm>
#include <memory>

#include "io/error.h"
#include "pipeline/random.h"
#include "pipeline/geometry/surface_sampling.h"

namespace partasm::pipeline {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Triangle = Kernel::Triangle_3;
using Point = Kernel::Point_3;
using TriangleList = std::vector<Triangle>;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleList::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

constexpr int kRefineSteps = 8;

Point to_point(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d to_vector(const Point& p) { return {p.x(), p.y(), p.z()}; }

// One part in normalized world units.
struct PartSurface {
    TriangleList triangles;
    std::unique_ptr<Tree> tree;
    std::vector<Point> probes;
    io::Bounds bounds;
};

Eigen::Vector3d apply(const Eigen::Matrix4d& m, const Eigen::Vector3d& p) {
    return m.topLeftCorner<3, 3>() * p + m.topRightCorner<3, 1>();
}

void build_surface(const io::Part& part, double scale, const ContactOptions& options,
                   std::uint64_t seed, PartSurface& s) {
    const io::Mesh& mesh = part.mesh;
    std::vector<Eigen::Vector3d> world(std::size_t(mesh.positions.rows()));
    for (Eigen::Index v = 0; v < mesh.positions.rows(); ++v) {
        world[std::size_t(v)] =
            apply(part.transform, mesh.positions.row(v).cast<double>().transpose()) / scale;
        s.bounds.extend(world[std::size_t(v)]);
    }
    for (Eigen::Index f = 0; f < mesh.triangles.rows(); ++f) {
        const Triangle t(to_point(world[mesh.triangles(f, 0)]),
                         to_point(world[mesh.triangles(f, 1)]),
                         to_point(world[mesh.triangles(f, 2)]));
        if (!t.is_degenerate()) s.triangles.push_back(t);
    }
    if (s.triangles.empty()) throw Error(ErrorKind::geometry, "zero surface area");
    s.tree = std::make_unique<Tree>(s.triangles.begin(), s.triangles.end());
    s.tree->accelerate_distance_queries();

    const PartSamples samples = sample_triangles_uniform(mesh, options.probe_points, seed);
    s.probes.reserve(std::size_t(samples.points.rows()) + world.size());
    for (Eigen::Index k = 0; k < samples.points.rows(); ++k)
        s.probes.push_back(to_point(
            apply(part.transform, samples.points.row(k).cast<double>().transpose()) / scale));
    for (const auto& w : world) s.probes.push_back(to_point(w));
}

double box_squared_distance(const io::Bounds& a, const io::Bounds& b) {
    const Eigen::Vector3d gap = (a.min - b.max).cwiseMax(b.min - a.max).cwiseMax(0.0);
    return gap.squaredNorm();
}

struct ClosestPair {
    Point on_i, on_j;
    double squared_distance = 1e300;
};

// Best probe of `from` against the surface of `to`.
void probe(const PartSurface& from, const PartSurface& to, bool from_is_i, ClosestPair& best) {
    for (const Point& p : from.probes) {
        const Point q = to.tree->closest_point(p);
        const double d = CGAL::squared_distance(p, q);
        if (d < best.squared_distance) {
            best.squared_distance = d;
            best.on_i = from_is_i ? p : q;
            best.on_j = from_is_i ? q : p;
        }
    }
}

ClosestPair closest_pair(const PartSurface& a, const PartSurface& b) {
    ClosestPair best;
    probe(a, b, true, best);
    probe(b, a, false, best);
    for (int step = 0; step < kRefineSteps; ++step) {
        const Point on_i = a.tree->closest_point(best.on_j);
        const Point on_j = b.tree->closest_point(on_i);
        const double d = CGAL::squared_distance(on_i, on_j);
        if (!(d < best.squared_distance)) break;
        best = {on_i, on_j, d};
    }
    return best;
}

}  // namespace

std::vector<Contact> find_contacts(const io::Scene& scene,
                                   const std::vector<CanonicalFrame>& frames, double scale,
                                   const ContactOptions& options) {
    PARTASM_ASSERT(frames.size() == scene.parts.size(), "find_contacts: one frame per part");
    if (!(scale > 0)) throw Error(ErrorKind::usage, "contacts: object scale must be positive");
    const std::size_t n = scene.parts.size();
    std::vector<PartSurface> surfaces(n);
    std::vector<std::exception_ptr> errors(n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        try {
            with_context("part '" + scene.parts[i].name + "'", [&] {
                build_surface(scene.parts[i], scale, options, mix64(options.seed) ^ mix64(i + 1),
                              surfaces[i]);
            });
        } catch (...) {
            errors[i] = std::current_exception();
        }
    });
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);

    // Candidate pairs: boxes within the threshold (the boxes bound the surfaces).
    std::vector<std::pair<int, int>> candidates;
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j)
            if (box_squared_distance(surfaces[i].bounds, surfaces[j].bounds) <
                options.squared_distance_threshold)
                candidates.emplace_back(int(i), int(j));

    std::vector<ClosestPair> pairs(candidates.size());
    tbb::parallel_for(std::size_t(0), candidates.size(), [&](std::size_t k) {
        pairs[k] = closest_pair(surfaces[std::size_t(candidates[k].first)],
                                surfaces[std::size_t(candidates[k].second)]);
    });

    // Normalized world point -> part canonical frame, normalized units.
    auto to_canonical = [&](int part, const Point& p) {
        const Eigen::Matrix4d world_to_canonical =
            frames[std::size_t(part)].local_to_canonical() *
            scene.parts[std::size_t(part)].transform.inverse();
        return Eigen::Vector3d(apply(world_to_canonical, to_vector(p) * scale) / scale);
    };
    std::vector<Contact> contacts;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
        const ClosestPair& c = pairs[k];
        if (!(c.squared_distance < options.squared_distance_threshold)) continue;
        const auto [i, j] = candidates[k];
        contacts.push_back({i, j, to_canonical(i, c.on_i), c.squared_distance});
        contacts.push_back({j, i, to_canonical(j, c.on_j), c.squared_distance});
    }
    std::sort(contacts.begin(), contacts.end(), [](const Contact& a, const Contact& b) {
        return a.i < b.i || (a.i == b.i && a.j < b.j);
    });
    return contacts;
}

}  // namespace partasm::pipeline
