// Geometric checks of generated shapes: closed parts, contacts, no interpenetration.
#include "pipeline/synth/validate.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <set>
#include <unordered_map>

namespace partasm::pipeline::synth {

namespace {

using V3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

struct WorldPart {
    std::vector<V3> v;
    std::vector<std::array<std::uint32_t, 3>> f;
    std::vector<V3> probes;  // vertices + points on the triangles
    V3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
};

/// Calls f with the probes of triangle abc: its centroid and the interior points of a grid
/// `spacing` apart along its edges (at most 24 steps), corners excluded (they are vertices).
template <class F>
void for_each_triangle_probe(const V3& a, const V3& b, const V3& c, double spacing, F&& f) {
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    double steps = std::ceil(longest / spacing);
    if (!(steps >= 1.0)) steps = 1.0;  // NaN, or a degenerate triangle
    const int k = static_cast<int>(std::min(steps, 24.0));
    f((a + b + c) / 3.0);
    for (int i = 0; i <= k; ++i)
        for (int j = 0; i + j <= k; ++j) {
            if ((i == 0 && j == 0) || i == k || j == k) continue;  // corners are vertices
            f(a + (b - a) * (static_cast<double>(i) / k) + (c - a) * (static_cast<double>(j) / k));
        }
}

/// The part in world coordinates; with spacing > 0 also its probes (vertices, then each
/// triangle's, for_each_triangle_probe).
WorldPart world_part(const io::Part& p, double spacing) {
    WorldPart w;
    const Eigen::MatrixX3d pos = io::world_positions(p);
    w.v.reserve(static_cast<std::size_t>(pos.rows()));
    for (Eigen::Index i = 0; i < pos.rows(); ++i) {
        const V3 x = pos.row(i).transpose();
        w.v.push_back(x);
        w.lo = w.lo.cwiseMin(x);
        w.hi = w.hi.cwiseMax(x);
    }
    if (spacing > 0) w.probes = w.v;
    for (Eigen::Index t = 0; t < p.mesh.triangles.rows(); ++t) {
        const std::array<std::uint32_t, 3> f{p.mesh.triangles(t, 0), p.mesh.triangles(t, 1),
                                             p.mesh.triangles(t, 2)};
        w.f.push_back(f);
        if (spacing > 0)
            for_each_triangle_probe(w.v[f[0]], w.v[f[1]], w.v[f[2]], spacing,
                                    [&w](const V3& q) { w.probes.push_back(q); });
    }
    return w;
}

/// Squared distance from p to triangle abc (Ericson, Real-Time Collision Detection 5.1.5).
double point_triangle_sq(const V3& p, const V3& a, const V3& b, const V3& c) {
    const V3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
    const V3 bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).squaredNorm();
    const V3 cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).squaredNorm();
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).squaredNorm();
    const double denom = 1.0 / (va + vb + vc);
    return (p - (a + ab * (vb * denom) + ac * (vc * denom))).squaredNorm();
}

double distance_sq_to(const WorldPart& w, const V3& p) {
    double best = 1e300;
    for (const auto& f : w.f)
        best = std::min(best, point_triangle_sq(p, w.v[f[0]], w.v[f[1]], w.v[f[2]]));
    return best;
}

/// Generalised winding number of a closed mesh around p (1 inside, 0 outside).
double winding(const WorldPart& w, const V3& p) {
    double total = 0.0;
    for (const auto& f : w.f) {
        const V3 a = w.v[f[0]] - p, b = w.v[f[1]] - p, c = w.v[f[2]] - p;
        const double la = a.norm(), lb = b.norm(), lc = c.norm();
        const double num = a.dot(b.cross(c));
        const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        total += 2.0 * std::atan2(num, den);
    }
    return total / (4.0 * kPi);
}

bool inside_box(const V3& p, const V3& lo, const V3& hi, double pad) {
    return (p.array() >= lo.array() - pad).all() && (p.array() <= hi.array() + pad).all();
}

struct PairResult {
    double min_distance = 1e300;
    double max_depth = 0.0;
};

/// Probes of a against b: closest approach and deepest probe inside b.
void probe_pair(const WorldPart& a, const WorldPart& b, double contact_tol, double depth_tol,
                PairResult& r) {
    for (const V3& p : a.probes) {
        if (!inside_box(p, b.lo, b.hi, contact_tol)) continue;
        const double d = std::sqrt(distance_sq_to(b, p));
        r.min_distance = std::min(r.min_distance, d);
        if (d > depth_tol && d > r.max_depth && inside_box(p, b.lo, b.hi, 0.0) &&
            winding(b, p) > 0.5)
            r.max_depth = d;
    }
}

std::string fmt(const char* f, double a) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, a);
    return buf;
}

}  // namespace

bool parts_within(const io::Part& pa, const io::Part& pb, double distance, double spacing) {
    // The probes of world_part(), made one triangle at a time and only for triangles whose box
    // reaches the other part's: the same answer as probing them all, without building the
    // thousands of probes of a large panel.
    const WorldPart a = world_part(pa, 0.0), b = world_part(pb, 0.0);
    if (!((a.lo.array() <= b.hi.array() + distance).all() &&
          (b.lo.array() <= a.hi.array() + distance).all()))
        return false;
    const double limit = distance * distance;
    const auto close = [&](const V3& p, const WorldPart& to) {
        if (!inside_box(p, to.lo, to.hi, distance)) return false;
        for (const auto& f : to.f)
            if (point_triangle_sq(p, to.v[f[0]], to.v[f[1]], to.v[f[2]]) < limit) return true;
        return false;
    };
    const auto any_probe_within = [&](const WorldPart& from, const WorldPart& to) {
        for (const V3& v : from.v)
            if (close(v, to)) return true;
        for (const auto& f : from.f) {
            const V3 &x = from.v[f[0]], &y = from.v[f[1]], &z = from.v[f[2]];
            const V3 lo = x.cwiseMin(y).cwiseMin(z), hi = x.cwiseMax(y).cwiseMax(z);
            if (!((lo.array() <= to.hi.array() + distance).all() &&
                  (to.lo.array() <= hi.array() + distance).all()))
                continue;
            bool hit = false;
            for_each_triangle_probe(x, y, z, spacing, [&](const V3& p) { hit = hit || close(p, to); });
            if (hit) return true;
        }
        return false;
    };
    return any_probe_within(a, b) || any_probe_within(b, a);
}

Eigen::Vector3d principal_extents(const io::Mesh& mesh) {
    double area = 0.0;
    V3 first = V3::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    for (Eigen::Index t = 0; t < mesh.triangles.rows(); ++t) {
        const V3 a = mesh.positions.row(mesh.triangles(t, 0)).cast<double>().transpose();
        const V3 b = mesh.positions.row(mesh.triangles(t, 1)).cast<double>().transpose();
        const V3 c = mesh.positions.row(mesh.triangles(t, 2)).cast<double>().transpose();
        const double w = 0.5 * (b - a).cross(c - a).norm();
        if (w <= 0.0) continue;
        const V3 s = a + b + c;
        area += w;
        first += w * s / 3.0;
        // Second moment of a uniform triangle: A/12 (sum v v^T + s s^T).
        second += w / 12.0 *
                  (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
    if (area <= 0.0) return V3::Zero();
    const V3 mean = first / area;
    const Eigen::Matrix3d cov = second / area - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    const Eigen::Matrix3d axes = es.eigenvectors();
    V3 lo = V3::Constant(1e300), hi = V3::Constant(-1e300);
    for (Eigen::Index i = 0; i < mesh.positions.rows(); ++i) {
        const V3 q = axes.transpose() * (mesh.positions.row(i).cast<double>().transpose() - mean);
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
    }
    V3 e = hi - lo;
    std::sort(e.data(), e.data() + 3, std::greater<double>());
    return e;
}

std::vector<int> extent_classes(const std::vector<Eigen::Vector3d>& extents, double threshold) {
    const std::size_t n = extents.size();
    std::vector<std::size_t> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](std::size_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            const double ni = extents[i].norm(), nj = extents[j].norm();
            const bool equal =
                (ni == 0.0 && nj == 0.0) ||
                (ni + nj > 0.0 && (extents[i] - extents[j]).norm() / (0.5 * (ni + nj)) < threshold);
            if (equal) parent[find(i)] = find(j);
        }
    std::vector<int> ids(n);
    std::map<std::size_t, int> dense;
    for (std::size_t i = 0; i < n; ++i) {
        const auto it = dense.emplace(find(i), static_cast<int>(dense.size())).first;
        ids[i] = it->second;
    }
    return ids;
}

bool copy_groups_match_extents(const SynthShape& shape, double threshold) {
    std::vector<Eigen::Vector3d> extents;
    extents.reserve(shape.scene.parts.size());
    for (const io::Part& p : shape.scene.parts) extents.push_back(principal_extents(p.mesh));
    const std::vector<int> classes = extent_classes(extents, threshold);
    // Both are dense ids in order of first appearance, so equal partitions give equal vectors.
    return classes == shape.copy_group;
}

std::vector<std::string> check_part_meshes(const SynthShape& shape) {
    std::vector<std::string> problems;
    for (const io::Part& p : shape.scene.parts) {
        const io::Mesh& m = p.mesh;
        std::unordered_map<std::uint64_t, int> edges;
        int degenerate = 0;
        for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
            for (int k = 0; k < 3; ++k) {
                const std::uint64_t a = m.triangles(t, k), b = m.triangles(t, (k + 1) % 3);
                ++edges[(a << 32) | b];
            }
            const V3 a = m.positions.row(m.triangles(t, 0)).cast<double>().transpose();
            const V3 b = m.positions.row(m.triangles(t, 1)).cast<double>().transpose();
            const V3 c = m.positions.row(m.triangles(t, 2)).cast<double>().transpose();
            if ((b - a).cross(c - a).norm() <= 1e-12) ++degenerate;
        }
        int bad = 0;
        for (const auto& [key, count] : edges) {
            const std::uint64_t rev = (key << 32) | (key >> 32);
            const auto it = edges.find(rev);
            if (count != 1 || it == edges.end() || it->second != 1) ++bad;
        }
        if (bad)
            problems.push_back(p.name + ": " + std::to_string(bad) +
                               " directed edges without exactly one opposite");
        if (degenerate)
            problems.push_back(p.name + ": " + std::to_string(degenerate) + " zero-area triangles");
        double vol = 0.0;
        for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
            const V3 a = m.positions.row(m.triangles(t, 0)).cast<double>().transpose();
            const V3 b = m.positions.row(m.triangles(t, 1)).cast<double>().transpose();
            const V3 c = m.positions.row(m.triangles(t, 2)).cast<double>().transpose();
            vol += a.dot(b.cross(c)) / 6.0;
        }
        if (!(vol > 0.0))
            problems.push_back(p.name + ": volume " + fmt("%g", vol) + " is not positive");
        if (p.transform.topLeftCorner<3, 3>().determinant() < 0.0)
            problems.push_back(p.name + ": reflecting transform");
    }
    return problems;
}

std::vector<std::string> validate_shape(const SynthShape& shape, const ValidateOptions& options) {
    std::vector<std::string> problems = check_part_meshes(shape);
    const auto& parts = shape.scene.parts;
    const int n = static_cast<int>(parts.size());
    if (n < 2 || n > 20) problems.push_back(std::to_string(n) + " parts (expected 2..20)");

    // Names <label>_<k>, k counting from 0 per label.
    std::map<std::string, int> counters;
    for (const io::Part& p : parts) {
        const std::string expect = p.label + "_" + std::to_string(counters[p.label]++);
        if (p.name != expect) problems.push_back(p.name + ": expected the name " + expect);
    }
    // Floor at y = 0.
    const io::Bounds box = io::world_bounds(shape.scene);
    if (std::abs(box.min.y()) > 1e-5)
        problems.push_back("lowest point at y = " + fmt("%g", box.min.y()));

    // Copy groups: exact copies, sizes <= 8, and the same partition as the extent classes.
    std::map<int, std::vector<int>> groups;
    for (int i = 0; i < n; ++i) groups[shape.copy_group[static_cast<std::size_t>(i)]].push_back(i);
    for (const auto& [g, members] : groups) {
        if (members.size() > 8)
            problems.push_back("copy group of " + std::to_string(members.size()) + " parts");
        const io::Mesh& m0 = parts[static_cast<std::size_t>(members[0])].mesh;
        for (int i : members) {
            const io::Mesh& m = parts[static_cast<std::size_t>(i)].mesh;
            if (m.positions.rows() != m0.positions.rows() ||
                m.triangles.rows() != m0.triangles.rows() || m.positions != m0.positions ||
                m.triangles != m0.triangles)
                problems.push_back(parts[static_cast<std::size_t>(i)].name +
                                   ": not an exact copy of " +
                                   parts[static_cast<std::size_t>(members[0])].name);
        }
    }
    std::vector<Eigen::Vector3d> extents;
    for (const io::Part& p : parts) extents.push_back(principal_extents(p.mesh));
    const std::vector<int> classes = extent_classes(extents, 0.1);
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
            const bool same_group = shape.copy_group[static_cast<std::size_t>(i)] ==
                                    shape.copy_group[static_cast<std::size_t>(j)];
            const bool same_class =
                classes[static_cast<std::size_t>(i)] == classes[static_cast<std::size_t>(j)];
            if (same_group != same_class)
                problems.push_back(parts[static_cast<std::size_t>(i)].name + " and " +
                                   parts[static_cast<std::size_t>(j)].name +
                                   (same_group ? ": copies but not equivalent by extents"
                                               : ": equivalent by extents but not copies"));
        }

    // Contacts and interpenetration.
    std::vector<WorldPart> w;
    w.reserve(static_cast<std::size_t>(n));
    for (const io::Part& p : parts) w.push_back(world_part(p, options.probe_spacing));
    const std::set<std::pair<int, int>> declared(shape.contacts.begin(), shape.contacts.end());
    const double tol = options.contact_tolerance;
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
            const WorldPart &a = w[static_cast<std::size_t>(i)],
                            &b = w[static_cast<std::size_t>(j)];
            const bool boxes_near = ((a.lo.array() <= b.hi.array() + tol).all() &&
                                     (b.lo.array() <= a.hi.array() + tol).all());
            const bool is_declared = declared.count({i, j}) > 0;
            const std::string names = parts[static_cast<std::size_t>(i)].name + " - " +
                                      parts[static_cast<std::size_t>(j)].name;
            if (!boxes_near) {
                if (is_declared)
                    problems.push_back(names + ": declared contact, but their boxes are apart");
                continue;
            }
            PairResult r;  // keep in step with part_distance
            probe_pair(a, b, tol, options.penetration_tolerance, r);
            probe_pair(b, a, tol, options.penetration_tolerance, r);
            const bool touching = r.min_distance < tol;
            if (is_declared && !touching)
                problems.push_back(names + ": declared contact, but " +
                                   fmt("%.4f", r.min_distance) + " m apart");
            if (!is_declared && touching && options.require_declared_contacts)
                problems.push_back(names + ": touching (" + fmt("%.5f", r.min_distance) +
                                   " m) but not declared");
            if (r.max_depth > options.penetration_tolerance)
                problems.push_back(names + ": interpenetrate by " + fmt("%.4f", r.max_depth) +
                                   " m");
        }
    return problems;
}

}  // namespace partasm::pipeline::synth
