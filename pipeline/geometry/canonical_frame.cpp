// Canonical frames (docs/geometry.md, "Canonical frames").
//
// CGAL::linear_least_squares_fitting_3 over the triangles (Dimension_tag<2>: the covariance is
// the area integral, so it does not depend on the tessellation or on sampling noise) gives the
// area-weighted centroid and, through the diagonalisation it performs, the principal axes.
#include "pipeline/geometry/canonical_frame.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/linear_least_squares_fitting_3.h>
#include <CGAL/min_quadrilateral_2.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "io/error.h"

namespace partasm::pipeline {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;

// CGAL's diagonalisation hook, used to keep all three eigenpairs of the covariance CGAL
// assembles (the fitting itself returns only the plane). It runs the iterative Eigen solver,
// which stays accurate for nearly equal eigenvalues where the closed form CGAL uses by default
// does not. CGAL calls it statically, so the result travels in thread-local storage.
struct RecordingDiagonalizeTraits {
    using Vector = std::array<double, 3>;
    using Matrix = std::array<double, 9>;
    using Covariance_matrix = std::array<double, 6>;

    struct Record {
        Eigen::Vector3d values = Eigen::Vector3d::Zero();       // ascending
        Eigen::Matrix3d vectors = Eigen::Matrix3d::Identity();  // columns, same order
        bool ok = false;
    };
    static Record& record() {
        thread_local Record r;
        return r;
    }

    static bool diagonalize_selfadjoint_covariance_matrix(const Covariance_matrix& cov,
                                                          Vector& values, Matrix& vectors) {
        Eigen::Matrix3d m;
        m << cov[0], cov[1], cov[2], cov[1], cov[3], cov[4], cov[2], cov[4], cov[5];
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(m);
        Record& r = record();
        r.ok = solver.info() == Eigen::Success;
        if (!r.ok) return false;
        r.values = solver.eigenvalues();
        r.vectors = solver.eigenvectors();
        for (int i = 0; i < 3; ++i) {
            values[std::size_t(i)] = r.values[i];
            for (int j = 0; j < 3; ++j) vectors[std::size_t(3 * i + j)] = r.vectors(j, i);
        }
        return true;
    }
    static bool diagonalize_selfadjoint_covariance_matrix(const Covariance_matrix& cov,
                                                          Vector& values) {
        Matrix unused;
        return diagonalize_selfadjoint_covariance_matrix(cov, values, unused);
    }
};

struct AreaCovariance {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // area-weighted mean of (x-c)(x-c)^T
};

// The exact area integrals CGAL's triangle fitting assembles (Dimension_tag<2>), in closed form:
// over a triangle with vertices v1..v3, area A and s = v1 + v2 + v3,
//   int x dA = A s / 3,   int x x^T dA = A / 12 (v1 v1^T + v2 v2^T + v3 v3^T + s s^T).
// Taken about the first vertex so that far-away parts lose no precision to cancellation.
// CGAL allocates its matrices per triangle; this is one pass without allocation
// (docs/geometry.md, "Canonical frames"; equal to CGAL's: CanonicalFrame.ClosedFormEqualsCgal).
AreaCovariance area_covariance(const std::vector<Kernel::Triangle_3>& triangles) {
    const auto& p0 = triangles.front()[0];
    const Eigen::Vector3d o(p0.x(), p0.y(), p0.z());
    double area = 0;
    Eigen::Vector3d first = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    for (const auto& t : triangles) {
        Eigen::Vector3d v[3];
        for (int k = 0; k < 3; ++k) v[k] = Eigen::Vector3d(t[k].x(), t[k].y(), t[k].z()) - o;
        const double a = 0.5 * (v[1] - v[0]).cross(v[2] - v[0]).norm();
        const Eigen::Vector3d s = v[0] + v[1] + v[2];
        area += a;
        first += (a / 3.0) * s;
        second.noalias() += (a / 12.0) * (v[0] * v[0].transpose() + v[1] * v[1].transpose() +
                                          v[2] * v[2].transpose() + s * s.transpose());
    }
    AreaCovariance r;
    const Eigen::Vector3d m = first / area;
    r.centroid = o + m;
    r.covariance = second / area - m * m.transpose();
    return r;
}

struct Moments {
    double area = 0;
    Eigen::Vector3d second = Eigen::Vector3d::Zero();  // area-weighted mean of f^2 per axis
    Eigen::Vector3d third = Eigen::Vector3d::Zero();   // area-weighted mean of f^3 per axis
};

// Exact area integrals of f^2 and f^3 for f linear over a triangle with vertex values f1..f3:
// int f^2 = A/6 * h2(f1,f2,f3), int f^3 = A/10 * h3(f1,f2,f3), h_k the complete homogeneous
// symmetric polynomial of degree k.
Moments moments(const std::vector<Kernel::Triangle_3>& triangles, const Eigen::Vector3d& c,
                const Eigen::Matrix3d& axes) {
    Moments m;
    for (const auto& t : triangles) {
        const double area = std::sqrt(t.squared_area());
        Eigen::Vector3d p[3];
        for (int k = 0; k < 3; ++k) p[k] = Eigen::Vector3d(t[k].x(), t[k].y(), t[k].z()) - c;
        m.area += area;
        for (int a = 0; a < 3; ++a) {
            const double f1 = axes.col(a).dot(p[0]), f2 = axes.col(a).dot(p[1]),
                         f3 = axes.col(a).dot(p[2]);
            const double h2 = f1 * f1 + f2 * f2 + f3 * f3 + f1 * f2 + f2 * f3 + f3 * f1;
            const double h3 = f1 * f1 * f1 + f2 * f2 * f2 + f3 * f3 * f3 + f1 * f1 * (f2 + f3) +
                              f2 * f2 * (f1 + f3) + f3 * f3 * (f1 + f2) + f1 * f2 * f3;
            m.second[a] += area / 6.0 * h2;
            m.third[a] += area / 10.0 * h3;
        }
    }
    m.second /= m.area;
    m.third /= m.area;
    return m;
}

// The local basis vector least aligned with `axis` (lowest index on ties), projected onto the
// plane orthogonal to it: a starting basis inside a degenerate eigenspace. The axes finally
// chosen there do not depend on it (in_plane_axes).
Eigen::Vector3d orthogonal_from_local(const Eigen::Vector3d& axis) {
    int best = 0;
    for (int k = 1; k < 3; ++k)
        if (std::abs(axis[k]) < std::abs(axis[best])) best = k;
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(best);
    return (e - axis * axis.dot(e)).normalized();
}

// Axes inside a degenerate (equal-variance) plane with unit normal `normal`: the edge
// directions of the minimum-area rectangle enclosing the vertices projected onto the plane
// (CGAL::min_rectangle_2 over their convex hull), the longer edge first. The rectangle moves
// with the part, so a rigidly moved part gets the same axes up to a symmetry of its outline:
// a square panel's axes follow its edges whatever its rotation. Returns {u, v} with
// u x v = normal. A hull with fewer than 3 points keeps the starting basis.
std::pair<Eigen::Vector3d, Eigen::Vector3d> in_plane_axes(
    const std::vector<Eigen::Vector3d>& vertices, const Eigen::Vector3d& normal) {
    using K2 = CGAL::Exact_predicates_inexact_constructions_kernel;
    const Eigen::Vector3d e1 = orthogonal_from_local(normal);
    const Eigen::Vector3d e2 = normal.cross(e1);
    std::vector<K2::Point_2> projected;
    projected.reserve(vertices.size());
    for (const auto& p : vertices) projected.emplace_back(p.dot(e1), p.dot(e2));
    std::vector<K2::Point_2> hull;
    CGAL::convex_hull_2(projected.begin(), projected.end(), std::back_inserter(hull));
    if (hull.size() < 3) return {e1, e2};
    std::vector<K2::Point_2> rect;
    CGAL::min_rectangle_2(hull.begin(), hull.end(), std::back_inserter(rect));
    if (rect.size() != 4) return {e1, e2};
    const Eigen::Vector2d a(CGAL::to_double(rect[1].x() - rect[0].x()),
                            CGAL::to_double(rect[1].y() - rect[0].y()));
    const Eigen::Vector2d b(CGAL::to_double(rect[2].x() - rect[1].x()),
                            CGAL::to_double(rect[2].y() - rect[1].y()));
    if (a.norm() == 0 || b.norm() == 0) return {e1, e2};
    const Eigen::Vector2d d = (a.norm() >= b.norm() ? a : b).normalized();
    const Eigen::Vector3d u = (d.x() * e1 + d.y() * e2).normalized();
    return {u, normal.cross(u)};
}

// Sign key of an axis that has no skew: the sign of its largest-magnitude local component
// (lowest index on ties).
double component_sign(const Eigen::Vector3d& axis) {
    int best = 0;
    for (int k = 1; k < 3; ++k)
        if (std::abs(axis[k]) > std::abs(axis[best]) + 1e-12) best = k;
    return axis[best] >= 0 ? 1.0 : -1.0;
}

/// The mesh's triangles of positive area; `used` marks the vertices any triangle refers to.
std::vector<Kernel::Triangle_3> surface_triangles(const io::Mesh& mesh, std::vector<char>& used) {
    std::vector<Kernel::Triangle_3> triangles;
    triangles.reserve(mesh.triangle_count());
    const auto nv = static_cast<std::uint32_t>(mesh.positions.rows());
    used.assign(std::size_t(nv), 0);
    for (Eigen::Index f = 0; f < mesh.triangles.rows(); ++f) {
        Kernel::Point_3 p[3];
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = mesh.triangles(f, k);
            if (v >= nv)
                throw Error(ErrorKind::format,
                            "triangle " + std::to_string(f) + " refers to a missing vertex");
            p[k] =
                Kernel::Point_3(mesh.positions(v, 0), mesh.positions(v, 1), mesh.positions(v, 2));
            used[v] = 1;
        }
        Kernel::Triangle_3 t(p[0], p[1], p[2]);
        if (t.squared_area() > 0) triangles.push_back(t);
    }
    if (triangles.empty()) throw Error(ErrorKind::geometry, "zero surface area");
    return triangles;
}

/// Eigen-decomposition of the area covariance (ascending) and the area-weighted centroid `c`,
/// by CGAL's fitting or the closed form (options.covariance).
RecordingDiagonalizeTraits::Record decompose_covariance(
    const std::vector<Kernel::Triangle_3>& triangles, const CanonicalFrameOptions& options,
    Eigen::Vector3d& c) {
    RecordingDiagonalizeTraits::Record rec;
    if (options.covariance == FrameCovariance::cgal) {
        Kernel::Plane_3 plane;
        Kernel::Point_3 centroid;
        RecordingDiagonalizeTraits::record().ok = false;
        CGAL::linear_least_squares_fitting_3(triangles.begin(), triangles.end(), plane, centroid,
                                             CGAL::Dimension_tag<2>(), Kernel(),
                                             RecordingDiagonalizeTraits());
        rec = RecordingDiagonalizeTraits::record();
        c = Eigen::Vector3d(centroid.x(), centroid.y(), centroid.z());
    } else {
        const AreaCovariance ac = area_covariance(triangles);
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(ac.covariance);
        rec.ok = solver.info() == Eigen::Success;
        rec.values = solver.eigenvalues();
        rec.vectors = solver.eigenvectors();
        c = ac.centroid;
    }
    if (!rec.ok) throw Error(ErrorKind::geometry, "canonical frame: eigen decomposition failed");
    return rec;
}

// Degenerate eigenspaces: pick axes from the geometry, not from the (arbitrary) basis
// the eigensolver returned, so that they move with the part (docs/geometry.md).
void resolve_tied_axes(const io::Mesh& mesh, const std::vector<Kernel::Triangle_3>& triangles,
                       const std::vector<char>& used, const Eigen::Vector3d& c,
                       const bool (&tie)[2], Eigen::Matrix3d& axes) {
    const auto nv = static_cast<std::uint32_t>(mesh.positions.rows());
    std::vector<Eigen::Vector3d> vertices;
    vertices.reserve(std::size_t(nv));
    for (std::uint32_t v = 0; v < nv; ++v)
        if (used[v]) vertices.push_back(mesh.positions.row(v).cast<double>().transpose() - c);
    if (tie[0] && tie[1]) {
        // Isotropic (cube, sphere): axis 1 along the normal of the largest triangle (on a
        // box, a face normal; ties between such triangles are symmetries of the part),
        // then the plane rule for axes 2 and 3.
        Eigen::Vector3d a1 = Eigen::Vector3d::UnitX();
        double best = 0;
        for (const auto& t : triangles) {
            const double area2 = t.squared_area();
            if (area2 <= best * (1 + 1e-9)) continue;
            const auto n = CGAL::cross_product(t[1] - t[0], t[2] - t[0]);
            a1 = Eigen::Vector3d(n.x(), n.y(), n.z()).normalized();
            best = area2;
        }
        const auto [u, v] = in_plane_axes(vertices, a1);
        axes.col(0) = a1;
        axes.col(1) = u;
        axes.col(2) = v;
    } else if (tie[0]) {
        const Eigen::Vector3d a3 = axes.col(2).normalized();
        const auto [u, v] = in_plane_axes(vertices, a3);
        axes.col(0) = u;
        axes.col(1) = v;
        axes.col(2) = a3;
    } else {
        const Eigen::Vector3d a1 = axes.col(0).normalized();
        const auto [u, v] = in_plane_axes(vertices, a1);
        axes.col(1) = u;
        axes.col(2) = v;
    }
}

// Signs: positive third moment along an axis; two signs are free in a right-handed frame,
// so skewed axes (in axis order) decide first, then symmetric ones by component_sign, and
// the remaining axis follows from right-handedness.
void orient_axes(const Moments& m, const CanonicalFrameOptions& options, Eigen::Matrix3d& axes) {
    std::array<int, 3> order{0, 1, 2};
    std::array<bool, 3> skewed{};
    std::array<double, 3> key{};
    for (int a = 0; a < 3; ++a) {
        const double sigma = std::sqrt(std::max(m.second[a], 0.0));
        skewed[std::size_t(a)] =
            sigma > 0 && std::abs(m.third[a]) >= options.skew_tie * sigma * sigma * sigma;
        key[std::size_t(a)] =
            skewed[std::size_t(a)] ? (m.third[a] > 0 ? 1.0 : -1.0) : component_sign(axes.col(a));
    }
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) {
        return skewed[std::size_t(x)] && !skewed[std::size_t(y)];
    });
    for (int k = 0; k < 2; ++k)
        axes.col(order[std::size_t(k)]) *= key[std::size_t(order[std::size_t(k)])];
    const int last = order[2];
    axes.col(last) = axes.col((last + 1) % 3).cross(axes.col((last + 2) % 3));
}

/// Extents of the used vertices along the canonical axes (columns of `axes`, origin c).
Eigen::Vector3d canonical_extents(const io::Mesh& mesh, const std::vector<char>& used,
                                  const Eigen::Vector3d& c, const Eigen::Matrix3d& axes) {
    const auto nv = static_cast<std::uint32_t>(mesh.positions.rows());
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
    for (std::uint32_t v = 0; v < nv; ++v) {
        if (!used[v]) continue;
        const Eigen::Vector3d q =
            axes.transpose() * (mesh.positions.row(v).cast<double>().transpose() - c);
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
    }
    return hi - lo;
}

}  // namespace

Eigen::Matrix4d CanonicalFrame::local_to_canonical() const {
    Eigen::Matrix4d inv = Eigen::Matrix4d::Identity();
    const Eigen::Matrix3d r = canonical_to_local.topLeftCorner<3, 3>();
    inv.topLeftCorner<3, 3>() = r.transpose();
    inv.topRightCorner<3, 1>() = -r.transpose() * canonical_to_local.topRightCorner<3, 1>();
    return inv;
}

CanonicalFrame fit_canonical_frame(const io::Mesh& mesh, const CanonicalFrameOptions& options) {
    std::vector<char> used;
    const std::vector<Kernel::Triangle_3> triangles = surface_triangles(mesh, used);
    Eigen::Vector3d c;
    const RecordingDiagonalizeTraits::Record rec = decompose_covariance(triangles, options, c);

    // Decreasing variance: columns of the ascending decomposition in reverse.
    Eigen::Matrix3d axes;
    axes << rec.vectors.col(2), rec.vectors.col(1), rec.vectors.col(0);
    const Eigen::Vector3d lambda(rec.values[2], rec.values[1], rec.values[0]);
    CanonicalFrame frame;
    auto tied = [&](double hi, double lo) {
        return hi - lo <= options.variance_tie * std::abs(hi);
    };
    frame.variance_tie[0] = tied(lambda[0], lambda[1]);
    frame.variance_tie[1] = tied(lambda[1], lambda[2]);
    if (frame.variance_tie[0] || frame.variance_tie[1])
        resolve_tied_axes(mesh, triangles, used, c, frame.variance_tie, axes);
    if (axes.determinant() < 0) axes.col(2) = -axes.col(2);

    const Moments m = moments(triangles, c, axes);
    orient_axes(m, options, axes);

    frame.canonical_to_local.topLeftCorner<3, 3>() = axes;
    frame.canonical_to_local.topRightCorner<3, 1>() = c;
    // Sign flips leave second moments unchanged, and the recomputed last axis is the old one up
    // to sign: the variances along the final axes are those already integrated.
    frame.variances = m.second;
    frame.extents = canonical_extents(mesh, used, c, axes);
    return frame;
}

io::MatrixX3f to_canonical_points(const CanonicalFrame& frame, const io::MatrixX3f& local_points) {
    const Eigen::Matrix4d m = frame.local_to_canonical();
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = m.topRightCorner<3, 1>();
    io::MatrixX3f out(local_points.rows(), 3);
    for (Eigen::Index i = 0; i < local_points.rows(); ++i)
        out.row(i) =
            (r * local_points.row(i).cast<double>().transpose() + t).cast<float>().transpose();
    return out;
}

io::MatrixX3f to_canonical_normals(const CanonicalFrame& frame,
                                   const io::MatrixX3f& local_normals) {
    const Eigen::Matrix3d r = frame.canonical_to_local.topLeftCorner<3, 3>().transpose();
    io::MatrixX3f out(local_normals.rows(), 3);
    for (Eigen::Index i = 0; i < local_normals.rows(); ++i)
        out.row(i) =
            (r * local_normals.row(i).cast<double>().transpose()).cast<float>().transpose();
    return out;
}

}  // namespace partasm::pipeline
