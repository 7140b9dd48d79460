// Label-preserving augmentations of training shapes (model/train/augment.h).
#include "model/train/augment.h"

#include <Eigen/Geometry>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <map>
#include <string>

namespace partasm::model {
namespace {

// Uniform in [0, 1) from the top 53 bits (std::uniform_real_distribution is
// implementation-defined).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Standard normal by Box-Muller (std::normal_distribution is implementation-defined).
double normal(std::mt19937_64& rng) {
    const double u1 = std::max(uniform01(rng), 1e-300), u2 = uniform01(rng);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// A canonical frame fitted to a point cloud (object space): the rule of
// pipeline/geometry/canonical_frame.h on points instead of triangles.
void fit_frame(const Eigen::MatrixX3d& x, Eigen::Matrix3d& axes, Eigen::Vector3d& centre) {
    centre = x.colwise().mean().transpose();
    const Eigen::MatrixX3d d = x.rowwise() - centre.transpose();
    const Eigen::Matrix3d cov = d.transpose() * d / double(std::max<Eigen::Index>(1, x.rows()));
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
    axes << solver.eigenvectors().col(2), solver.eigenvectors().col(1),
        solver.eigenvectors().col(0);
    if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
    const Eigen::MatrixX3d f = d * axes;
    std::array<int, 3> order{0, 1, 2};
    std::array<bool, 3> skewed{};
    std::array<double, 3> key{};
    for (int a = 0; a < 3; ++a) {
        const double second = f.col(a).squaredNorm() / double(std::max<Eigen::Index>(1, f.rows()));
        const double third = f.col(a).array().cube().mean();
        const double sigma = std::sqrt(std::max(second, 0.0));
        skewed[std::size_t(a)] = sigma > 0 && std::abs(third) >= 1e-3 * sigma * sigma * sigma;
        int big = 0;
        for (int k = 1; k < 3; ++k)
            if (std::abs(axes(k, a)) > std::abs(axes(big, a)) + 1e-12) big = k;
        key[std::size_t(a)] =
            skewed[std::size_t(a)] ? (third > 0 ? 1.0 : -1.0) : (axes(big, a) >= 0 ? 1.0 : -1.0);
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return skewed[std::size_t(a)] && !skewed[std::size_t(b)];
    });
    for (int k = 0; k < 2; ++k)
        axes.col(order[std::size_t(k)]) *= key[std::size_t(order[std::size_t(k)])];
    const int last = order[2];
    axes.col(last) = axes.col((last + 1) % 3).cross(axes.col((last + 2) % 3));
}

// The largest canonical bounding-box extent over the clouds (the normalization scale's rule).
double largest_extent(const std::vector<io::PointMatrix>& clouds) {
    double e = 0;
    for (const io::PointMatrix& c : clouds)
        if (c.rows())
            e = std::max(e, double((c.colwise().maxCoeff() - c.colwise().minCoeff()).maxCoeff()));
    return e;
}

Eigen::Matrix3d rotation_of(const io::PoseMatrix& poses, Eigen::Index i) {
    return Eigen::Quaterniond(poses(i, 3), poses(i, 4), poses(i, 5), poses(i, 6))
        .normalized()
        .toRotationMatrix();
}

Eigen::Vector3d translation_of(const io::PoseMatrix& poses, Eigen::Index i) {
    return Eigen::Vector3d(poses(i, 0), poses(i, 1), poses(i, 2));
}

// Row i of `poses` = (t, q(R)) with q normalized and w >= 0.
void set_pose(io::PoseMatrix& poses, Eigen::Index i, const Eigen::Matrix3d& rotation,
              const Eigen::Vector3d& t) {
    Eigen::Quaterniond q(rotation);
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    poses.row(i) << float(t.x()), float(t.y()), float(t.z()), float(q.w()), float(q.x()),
        float(q.y()), float(q.z());
}

// A record of `parts` parts with r's identity (id, category, split, source, normalization),
// zero poses and no contacts; the caller fills the parts.
io::ShapeRecord empty_like(const io::ShapeRecord& r, std::size_t parts) {
    io::ShapeRecord out;
    out.shape_id = r.shape_id;
    out.category = r.category;
    out.split = r.split;
    out.source = r.source;
    out.scale = r.scale;
    out.centre = r.centre;
    out.poses = io::PoseMatrix::Zero(Eigen::Index(parts), 7);
    out.contacts = io::ContactMatrix::Zero(Eigen::Index(parts * parts), 4);
    return out;
}

// Per part, one factor per equivalence class: draw(i) is called for the first part i of each
// class, in part order (so the random stream is consumed in that order), and its value is shared
// by the whole class.
template <class Draw>
std::vector<Eigen::Vector3f> per_class_factors(const io::ShapeRecord& r, Draw draw) {
    const std::size_t P = r.part_count();
    std::vector<Eigen::Vector3f> out(P);
    std::map<std::int32_t, Eigen::Vector3f> drawn;
    for (std::size_t i = 0; i < P; ++i) {
        const std::int32_t c =
            i < r.equivalence.size() ? r.equivalence[i] : static_cast<std::int32_t>(i);
        auto it = drawn.find(c);
        if (it == drawn.end()) it = drawn.emplace(c, draw(i)).first;
        out[i] = it->second;
    }
    return out;
}

// The merge groups of one shape (AugmentOptions::merge): whole classes, then touching pairs.
std::vector<std::vector<std::size_t>> merge_groups(const io::ShapeRecord& r, std::mt19937_64& rng) {
    const std::size_t P = r.part_count();
    std::vector<std::size_t> parent(P);
    for (std::size_t i = 0; i < P; ++i) parent[i] = i;
    const auto find = [&](std::size_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    std::map<std::int32_t, std::vector<std::size_t>> classes;
    for (std::size_t i = 0; i < P; ++i) classes[r.equivalence[i]].push_back(i);
    for (const auto& [c, members] : classes)
        if (members.size() > 1 && uniform01(rng) < 0.5)
            for (std::size_t m : members) parent[find(m)] = find(members[0]);
    for (std::size_t i = 0; i < P; ++i)
        for (std::size_t j = i + 1; j < P; ++j)
            if (r.contacts(r.contact_row(i, j), 0) > 0.5f && find(i) != find(j) &&
                uniform01(rng) < 0.25)
                parent[find(j)] = find(i);
    std::map<std::size_t, std::vector<std::size_t>> by_root;
    for (std::size_t i = 0; i < P; ++i) by_root[find(i)].push_back(i);
    std::vector<std::vector<std::size_t>> groups;
    for (auto& [root, members] : by_root)
        if (members.size() > 1) groups.push_back(members);
    return groups;
}

}  // namespace

io::ShapeRecord merge_parts(const io::ShapeRecord& r,
                            const std::vector<std::vector<std::size_t>>& groups) {
    const std::size_t P = r.part_count();
    const Eigen::Index n = r.points.empty() ? 0 : r.points.front().rows();
    // New part k: the record parts it is made of; owner[i]: the new part of record part i.
    std::vector<std::vector<std::size_t>> members;
    std::vector<std::size_t> owner(P, P);
    for (std::size_t i = 0; i < P; ++i) {
        if (owner[i] != P) continue;
        std::vector<std::size_t> m = {i};
        for (const auto& g : groups)
            if (std::find(g.begin(), g.end(), i) != g.end()) m = g;
        std::sort(m.begin(), m.end());
        for (std::size_t x : m) owner[x] = members.size();
        members.push_back(m);
    }
    const std::size_t Q = members.size();
    io::ShapeRecord out = empty_like(r, Q);
    std::vector<Eigen::Matrix3d> rot(Q);
    std::vector<Eigen::Vector3d> tr(Q);
    std::vector<std::int32_t> cls(Q);
    std::int32_t next_class =
        1 +
        (r.equivalence.empty() ? 0 : *std::max_element(r.equivalence.begin(), r.equivalence.end()));
    for (std::size_t k = 0; k < Q; ++k) {
        const std::vector<std::size_t>& m = members[k];
        std::string name;
        for (std::size_t x : m) name += (name.empty() ? "" : "+") + r.part_names[x];
        out.part_names.push_back(name);
        out.part_labels.push_back(m.size() == 1 ? r.part_labels[m[0]] : "");
        if (m.size() == 1) {
            out.points.push_back(r.points[m[0]]);
            rot[k] = rotation_of(r.poses, Eigen::Index(m[0]));
            tr[k] = translation_of(r.poses, Eigen::Index(m[0]));
            cls[k] = r.equivalence[m[0]];
            continue;
        }
        // Object-space points of the members in turn: point j of the result is point j / |m| of
        // member j % |m| (clouds are in farthest-point order, so each member's prefix is spread).
        Eigen::MatrixX3d x(n, 3);
        for (Eigen::Index j = 0; j < n; ++j) {
            const std::size_t who = m[std::size_t(j) % m.size()];
            const Eigen::Index row =
                std::min<Eigen::Index>(j / Eigen::Index(m.size()), r.points[who].rows() - 1);
            x.row(j) = (rotation_of(r.poses, Eigen::Index(who)) *
                            r.points[who].row(row).transpose().cast<double>() +
                        translation_of(r.poses, Eigen::Index(who)))
                           .transpose();
        }
        fit_frame(x, rot[k], tr[k]);
        out.points.push_back(((x.rowwise() - tr[k].transpose()) * rot[k]).cast<float>());
        cls[k] = next_class++;
    }
    // Contacts: a merged part touches what any member touched, at that member's point.
    for (std::size_t i = 0; i < P; ++i)
        for (std::size_t j = 0; j < P; ++j) {
            const std::size_t a = owner[i], b = owner[j];
            if (a == b || r.contacts(r.contact_row(i, j), 0) < 0.5f) continue;
            const Eigen::Index row = Eigen::Index(a * Q + b);
            if (out.contacts(row, 0) > 0.5f) continue;
            const Eigen::Vector3d at =
                rotation_of(r.poses, Eigen::Index(i)) *
                    r.contacts.row(r.contact_row(i, j)).tail<3>().transpose().cast<double>() +
                translation_of(r.poses, Eigen::Index(i));
            const Eigen::Vector3d local = rot[a].transpose() * (at - tr[a]);
            out.contacts.row(row) << 1.0f, float(local.x()), float(local.y()), float(local.z());
        }
    // Renormalize when a merged part is larger than every old one (scale = largest extent).
    const double extent = largest_extent(out.points), old_extent = largest_extent(r.points);
    const double shrink = old_extent > 0 && extent > old_extent ? old_extent / extent : 1.0;
    for (std::size_t k = 0; k < Q; ++k) {
        if (shrink != 1.0) {
            out.points[k] *= float(shrink);
            tr[k] *= shrink;
        }
        set_pose(out.poses, Eigen::Index(k), rot[k], tr[k]);
    }
    if (shrink != 1.0) {
        out.contacts.rightCols<3>() *= float(shrink);
        out.scale = r.scale / shrink;
    }
    // Classes renumbered in order of first appearance.
    std::map<std::int32_t, std::int32_t> renumber;
    for (std::int32_t c : cls) {
        const auto it = renumber.emplace(c, std::int32_t(renumber.size())).first;
        out.equivalence.push_back(it->second);
    }
    return out;
}

io::ShapeRecord transform_object(const io::ShapeRecord& r, const Eigen::Matrix3d& m) {
    const std::size_t P = r.part_count();
    io::ShapeRecord out = r;
    out.normals.clear();
    std::vector<Eigen::Matrix3d> R(P), rot(P);  // old and refitted frames
    std::vector<Eigen::Vector3d> t(P), tr(P);
    for (std::size_t i = 0; i < P; ++i) {
        R[i] = rotation_of(r.poses, Eigen::Index(i));
        t[i] = translation_of(r.poses, Eigen::Index(i));
        const Eigen::MatrixX3d x =
            ((r.points[i].cast<double>() * R[i].transpose()).rowwise() + t[i].transpose()) *
            m.transpose();
        fit_frame(x, rot[i], tr[i]);
        out.points[i] = ((x.rowwise() - tr[i].transpose()) * rot[i]).cast<float>();
    }
    for (std::size_t i = 0; i < P; ++i)
        for (std::size_t j = 0; j < P; ++j) {
            const Eigen::Index row = r.contact_row(i, j);
            if (i == j || r.contacts(row, 0) == 0) continue;
            const Eigen::Vector3d c = r.contacts.row(row).tail<3>().transpose().cast<double>();
            const Eigen::Vector3d at = m * (R[i] * c + t[i]);
            out.contacts.row(row).tail<3>() =
                (rot[i].transpose() * (at - tr[i])).transpose().cast<float>();
        }
    const double extent = largest_extent(out.points), old_extent = largest_extent(r.points);
    const double grow = extent > 0 && old_extent > 0 ? old_extent / extent : 1.0;
    for (std::size_t i = 0; i < P; ++i) {
        out.points[i] *= float(grow);
        tr[i] *= grow;
        set_pose(out.poses, Eigen::Index(i), rot[i], tr[i]);
    }
    out.contacts.rightCols<3>() *= float(grow);
    out.scale = r.scale / grow;
    return out;
}

io::ShapeRecord keep_parts(const io::ShapeRecord& r, const std::vector<std::size_t>& keep) {
    const std::size_t Q = keep.size();
    io::ShapeRecord out = empty_like(r, Q);
    if (Q == 0) return out;
    // Bounding box of the kept parts' posed points (normalized object space).
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (std::size_t i : keep) {
        const Eigen::Matrix3d R = rotation_of(r.poses, Eigen::Index(i));
        const Eigen::Vector3d t = translation_of(r.poses, Eigen::Index(i));
        const Eigen::MatrixX3d x =
            (r.points[i].cast<double>() * R.transpose()).rowwise() + t.transpose();
        if (x.rows() == 0) continue;
        lo = lo.cwiseMin(x.colwise().minCoeff().transpose());
        hi = hi.cwiseMax(x.colwise().maxCoeff().transpose());
    }
    const Eigen::Vector3d c = (lo.array() <= hi.array()).all() ? Eigen::Vector3d(0.5 * (lo + hi))
                                                               : Eigen::Vector3d::Zero();
    std::vector<io::PointMatrix> clouds;
    for (std::size_t i : keep) clouds.push_back(r.points[i]);
    const double extent = largest_extent(clouds), old_extent = largest_extent(r.points);
    const double grow = extent > 0 && old_extent > 0 ? old_extent / extent : 1.0;
    std::map<std::int32_t, std::int32_t> renumber;
    for (std::size_t k = 0; k < Q; ++k) {
        const std::size_t i = keep[k];
        out.part_names.push_back(r.part_names[i]);
        out.part_labels.push_back(i < r.part_labels.size() ? r.part_labels[i] : "");
        out.points.push_back(r.points[i] * float(grow));
        if (i < r.normals.size() && r.normals.size() == r.part_count())
            out.normals.push_back(r.normals[i]);
        const Eigen::Vector3d t = (translation_of(r.poses, Eigen::Index(i)) - c) * grow;
        out.poses.row(Eigen::Index(k)) = r.poses.row(Eigen::Index(i));
        out.poses(Eigen::Index(k), 0) = float(t.x());
        out.poses(Eigen::Index(k), 1) = float(t.y());
        out.poses(Eigen::Index(k), 2) = float(t.z());
        const std::int32_t cls = i < r.equivalence.size() ? r.equivalence[i] : std::int32_t(i);
        out.equivalence.push_back(
            renumber.emplace(cls, std::int32_t(renumber.size())).first->second);
        for (std::size_t m = 0; m < Q; ++m) {
            const Eigen::Index from = r.contact_row(i, keep[m]);
            if (m == k || r.contacts(from, 0) == 0) continue;
            out.contacts.row(Eigen::Index(k * Q + m)) << r.contacts(from, 0),
                r.contacts.row(from).tail<3>() * float(grow);
        }
    }
    out.scale = r.scale / grow;
    out.centre = r.centre + c * r.scale;
    return out;
}

io::ShapeRecord augment_shape(const io::ShapeRecord& record, const AugmentOptions& o,
                              std::mt19937_64& rng) {
    io::ShapeRecord r = record;
    if (o.drop > 0 && r.part_count() > 2 && uniform01(rng) < o.drop) {
        // Whole classes, each gone with probability 1/3; at least two parts stay.
        std::map<std::int32_t, bool> gone;
        for (std::size_t i = 0; i < r.part_count(); ++i) {
            const std::int32_t c = i < r.equivalence.size() ? r.equivalence[i] : std::int32_t(i);
            if (!gone.count(c)) gone[c] = uniform01(rng) < 1.0 / 3.0;
        }
        std::vector<std::size_t> keep;
        for (std::size_t i = 0; i < r.part_count(); ++i)
            if (!gone[i < r.equivalence.size() ? r.equivalence[i] : std::int32_t(i)])
                keep.push_back(i);
        if (keep.size() >= 2 && keep.size() < r.part_count()) r = keep_parts(r, keep);
    }
    if ((o.stretch > 0 || o.mirror > 0) && r.part_count() > 0) {
        Eigen::Vector3d d = Eigen::Vector3d::Ones();
        if (o.stretch > 0)
            for (int a = 0; a < 3; ++a) d[a] = 1.0 + o.stretch * (2.0 * uniform01(rng) - 1.0);
        if (o.mirror > 0 && uniform01(rng) < o.mirror) d[0] = -d[0];
        if (d != Eigen::Vector3d::Ones()) r = transform_object(r, d.asDiagonal().toDenseMatrix());
    }
    if (o.merge > 0 && r.part_count() > 1 && uniform01(rng) < o.merge) {
        const std::vector<std::vector<std::size_t>> groups = merge_groups(r, rng);
        if (!groups.empty()) r = merge_parts(r, groups);
    }
    const std::size_t P = r.part_count();
    // Per-part linear map of the canonical frame: L = F * S (flip after scale; both diagonal).
    std::vector<Eigen::Vector3f> diag(P, Eigen::Vector3f::Ones());
    if (o.scale > 0)
        diag = per_class_factors(r, [&](std::size_t) {
            Eigen::Vector3f s;
            for (int a = 0; a < 3; ++a)
                s[a] = static_cast<float>(1.0 + o.scale * (2.0 * uniform01(rng) - 1.0));
            return s;
        });
    if (o.thicken > 0) {
        const std::vector<Eigen::Vector3f> thick = per_class_factors(r, [&](std::size_t i) {
            Eigen::Vector3f s = Eigen::Vector3f::Ones();
            if (uniform01(rng) >= 0.5 || r.points[i].rows() == 0) return s;
            const Eigen::Array3f e =
                (r.points[i].colwise().maxCoeff() - r.points[i].colwise().minCoeff())
                    .transpose()
                    .array() *
                diag[i].array();
            const float big = e.maxCoeff();
            for (int a = 0; a < 3; ++a) {
                const double f = 1.0 + o.thicken * uniform01(rng);
                if (big > 0 && e[a] < 0.3f * big)
                    s[a] = float(std::min(f, 0.9 * big / std::max(e[a], 1e-6f)));
            }
            return s;
        });
        for (std::size_t i = 0; i < P; ++i) diag[i] = diag[i].cwiseProduct(thick[i]);
    }
    std::vector<Eigen::Vector3f> flip(P, Eigen::Vector3f::Ones());
    if (o.flip > 0)
        for (std::size_t i = 0; i < P; ++i) {
            if (uniform01(rng) >= o.flip) continue;
            const int keep = static_cast<int>(rng() % 3);  // the axis whose sign stays
            for (int a = 0; a < 3; ++a) flip[i][a] = a == keep ? 1.0f : -1.0f;
        }
    for (std::size_t i = 0; i < P; ++i) {
        const Eigen::Vector3f L = flip[i].cwiseProduct(diag[i]);
        if (L != Eigen::Vector3f::Ones()) {
            r.points[i] = (r.points[i].array().rowwise() * L.transpose().array()).matrix();
            for (std::size_t j = 0; j < P; ++j) {
                const Eigen::Index row = r.contact_row(i, j);
                if (r.contacts(row, 0) != 0)
                    r.contacts.row(row).tail<3>() =
                        r.contacts.row(row).tail<3>().cwiseProduct(L.transpose());
            }
        }
        if (flip[i] != Eigen::Vector3f::Ones()) {
            Eigen::Quaternionf q(r.poses(i, 3), r.poses(i, 4), r.poses(i, 5), r.poses(i, 6));
            const Eigen::Matrix3f R = q.normalized().toRotationMatrix() * flip[i].asDiagonal();
            Eigen::Quaternionf q2(R);
            q2.normalize();
            if (q2.w() < 0) q2.coeffs() = -q2.coeffs();
            r.poses(i, 3) = q2.w();
            r.poses(i, 4) = q2.x();
            r.poses(i, 5) = q2.y();
            r.poses(i, 6) = q2.z();
            if (i < r.normals.size())
                r.normals[i] =
                    (r.normals[i].array().rowwise() * flip[i].transpose().array()).matrix();
        }
    }
    if (o.scale > 0 || o.thicken > 0) r.normals.clear();
    if (o.noise > 0)
        for (io::PointMatrix& m : r.points)
            for (Eigen::Index k = 0; k < m.rows(); ++k)
                for (int a = 0; a < 3; ++a) m(k, a) += static_cast<float>(o.noise * normal(rng));
    return r;
}

}  // namespace partasm::model
