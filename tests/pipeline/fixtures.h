// Meshes and scenes built in code for the pipeline tests (boxes, a chair-like object).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "io/scene.h"
#include "pipeline/random.h"
#include "tests/support/test_support.h"

namespace partasm::test {

/// Axis-aligned box [lo, hi] as 12 triangles with outward counter-clockwise winding
/// (8 shared vertices).
inline io::Mesh make_box_mesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    io::Mesh m;
    m.positions.resize(8, 3);
    for (int i = 0; i < 8; ++i)
        m.positions.row(i) << float(i & 1 ? hi.x() : lo.x()), float(i & 2 ? hi.y() : lo.y()),
            float(i & 4 ? hi.z() : lo.z());
    // Each face as a quad (a, b, c, d) counter-clockwise seen from outside.
    const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5},   // -x, +x
                             {0, 1, 5, 4}, {2, 6, 7, 3},   // -y, +y
                             {0, 2, 3, 1}, {4, 5, 7, 6}};  // -z, +z
    m.triangles.resize(12, 3);
    for (int f = 0; f < 6; ++f) {
        m.triangles.row(2 * f) << quads[f][0], quads[f][1], quads[f][2];
        m.triangles.row(2 * f + 1) << quads[f][0], quads[f][2], quads[f][3];
    }
    return m;
}

/// Appends b to a (vertices and triangles).
inline void append_mesh(io::Mesh& a, const io::Mesh& b) {
    const auto base = static_cast<std::uint32_t>(a.positions.rows());
    io::MatrixX3f p(a.positions.rows() + b.positions.rows(), 3);
    p << a.positions, b.positions;
    io::MatrixX3u t(a.triangles.rows() + b.triangles.rows(), 3);
    t << a.triangles, (b.triangles.array() + base).matrix();
    a.positions = p;
    a.triangles = t;
}

/// An asymmetric shape: a 1 x 2 x 3 box with a 0.4 x 0.5 x 0.6 box stuck to one corner
/// (distinct variances and non-zero third moments along every axis).
inline io::Mesh make_asymmetric_mesh() {
    io::Mesh m = make_box_mesh({0, 0, 0}, {1, 2, 3});
    append_mesh(m, make_box_mesh({1, 0, 0}, {1.4, 0.5, 0.6}));
    return m;
}

/// Applies a 4x4 transform to a mesh's vertices.
inline io::Mesh transformed(const io::Mesh& mesh, const Eigen::Matrix4d& m) {
    io::Mesh out = mesh;
    for (Eigen::Index i = 0; i < out.positions.rows(); ++i) {
        const Eigen::Vector4d p(mesh.positions(i, 0), mesh.positions(i, 1), mesh.positions(i, 2),
                                1.0);
        out.positions.row(i) = (m * p).head<3>().cast<float>().transpose();
    }
    return out;
}

/// A random rigid motion (rotation from a random unit quaternion, translation in [-5, 5]^3).
inline Eigen::Matrix4d random_rigid(std::uint64_t seed) {
    pipeline::Random rng(seed);
    Eigen::Quaterniond q(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1),
                         rng.uniform(-1, 1));
    q.normalize();
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = q.toRotationMatrix();
    m.topRightCorner<3, 1>() =
        Eigen::Vector3d(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    return m;
}

inline io::Part make_part(const std::string& name, io::Mesh mesh,
                          const Eigen::Matrix4d& transform = Eigen::Matrix4d::Identity()) {
    io::Part p;
    p.name = name;
    p.mesh = std::move(mesh);
    p.transform = transform;
    return p;
}

/// A chair-like object, in metres: a 0.5 x 0.5 x 0.05 seat at height 0.45, four 0.05 x 0.05 x 0.45
/// legs under its corners (touching it), a 0.5 x 0.05 x 0.5 back standing on its rear edge.
/// Each part's mesh is centred at its own origin and placed by its transform.
/// Parts: seat, leg_0..leg_3, back.
inline io::Scene make_box_chair_scene() {
    io::Scene s;
    auto add = [&](const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
        const Eigen::Vector3d c = 0.5 * (lo + hi);
        Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
        t.topRightCorner<3, 1>() = c;
        s.parts.push_back(make_part(name, make_box_mesh(lo - c, hi - c), t));
    };
    add("seat", {0, 0, 0.45}, {0.5, 0.5, 0.5});
    const double x[2] = {0.0, 0.45};
    int k = 0;
    for (double lx : x)
        for (double ly : x) {
            add("leg_" + std::to_string(k++), {lx, ly, 0.0}, {lx + 0.05, ly + 0.05, 0.45});
        }
    add("back", {0, 0.45, 0.5}, {0.5, 0.5, 1.0});
    s.source = "chair (test fixture)";
    return s;
}

}  // namespace partasm::test
