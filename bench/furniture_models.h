// Procedural furniture for the benchmarks (sampling_bench, render_bench): a 20-part chair made
// of subdivided boxes and cylinders, with a triangle budget set by its detail level (the default
// gives 49,920 triangles).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "io/scene.h"

namespace partasm::bench {

struct ChairDetail {
    int box_subdivisions = 10;   ///< quads per box face edge: 12 n^2 triangles per box
    int cylinder_segments = 48;  ///< around; 2 s (rings + 1) triangles per cylinder
    int cylinder_rings = 34;     ///< along
};

inline io::Part make_box(const std::string& name, const Eigen::Vector3f& lo,
                         const Eigen::Vector3f& hi, int n) {
    io::Part part;
    part.name = name;
    io::Mesh& m = part.mesh;
    const int per_face_v = (n + 1) * (n + 1), per_face_t = 2 * n * n;
    m.positions.resize(6 * per_face_v, 3);
    m.normals.resize(6 * per_face_v, 3);
    m.triangles.resize(6 * per_face_t, 3);
    int v = 0, t = 0;
    for (int axis = 0; axis < 3; ++axis)
        for (int sign = 0; sign < 2; ++sign) {
            const int ua = (axis + 1) % 3, wa = (axis + 2) % 3;
            const int base = v;
            for (int j = 0; j <= n; ++j)
                for (int i = 0; i <= n; ++i) {
                    Eigen::Vector3f p, nn = Eigen::Vector3f::Zero();
                    p[axis] = sign ? hi[axis] : lo[axis];
                    p[ua] = lo[ua] + (hi[ua] - lo[ua]) * i / n;
                    p[wa] = lo[wa] + (hi[wa] - lo[wa]) * j / n;
                    nn[axis] = sign ? 1.0f : -1.0f;
                    m.positions.row(v) = p.transpose();
                    m.normals.row(v++) = nn.transpose();
                }
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const auto a = std::uint32_t(base + j * (n + 1) + i), b = a + 1,
                               c = a + std::uint32_t(n + 1), d = c + 1;
                    if (sign) {
                        m.triangles.row(t++) << a, b, d;
                        m.triangles.row(t++) << a, d, c;
                    } else {
                        m.triangles.row(t++) << a, d, b;
                        m.triangles.row(t++) << a, c, d;
                    }
                }
        }
    return part;
}

/// A closed cylinder from `from` to `to` (its axis), smooth side normals, flat caps.
inline io::Part make_cylinder(const std::string& name, const Eigen::Vector3f& from,
                              const Eigen::Vector3f& to, float radius, int segments, int rings) {
    io::Part part;
    part.name = name;
    io::Mesh& m = part.mesh;
    const Eigen::Vector3f axis = (to - from).normalized();
    const Eigen::Vector3f ref =
        std::abs(axis.y()) < 0.9f ? Eigen::Vector3f::UnitY() : Eigen::Vector3f::UnitX();
    const Eigen::Vector3f u = axis.cross(ref).normalized(), w = axis.cross(u);
    const int side_v = segments * (rings + 1);
    m.positions.resize(side_v + 2 * (segments + 1), 3);
    m.normals.resize(m.positions.rows(), 3);
    m.triangles.resize(2 * segments * rings + 2 * segments, 3);
    int v = 0, t = 0;
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const float a = 2.0f * std::numbers::pi_v<float> * s / segments;
            const Eigen::Vector3f dir = std::cos(a) * u + std::sin(a) * w;
            m.positions.row(v) =
                (from + (to - from) * (float(r) / rings) + radius * dir).transpose();
            m.normals.row(v++) = dir.transpose();
        }
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const auto a = std::uint32_t(r * segments + s),
                       b = std::uint32_t(r * segments + (s + 1) % segments);
            const auto c = a + std::uint32_t(segments), d = b + std::uint32_t(segments);
            m.triangles.row(t++) << a, b, d;
            m.triangles.row(t++) << a, d, c;
        }
    for (int cap = 0; cap < 2; ++cap) {
        const Eigen::Vector3f centre = cap ? to : from;
        const Eigen::Vector3f nn = cap ? axis : Eigen::Vector3f(-axis);
        const auto c0 = std::uint32_t(v);
        m.positions.row(v) = centre.transpose();
        m.normals.row(v++) = nn.transpose();
        for (int s = 0; s < segments; ++s) {
            const float a = 2.0f * std::numbers::pi_v<float> * s / segments;
            m.positions.row(v) =
                (centre + radius * (std::cos(a) * u + std::sin(a) * w)).transpose();
            m.normals.row(v++) = nn.transpose();
        }
        for (int s = 0; s < segments; ++s) {
            const auto a = c0 + 1 + std::uint32_t(s),
                       b = c0 + 1 + std::uint32_t((s + 1) % segments);
            if (cap)
                m.triangles.row(t++) << c0, a, b;
            else
                m.triangles.row(t++) << c0, b, a;
        }
    }
    return part;
}

/// A chair of 20 parts (Y up, metres); `seed` varies its proportions.
inline io::Scene make_chair(unsigned seed, const ChairDetail& d = {}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> jitter(0.85f, 1.15f);
    const float w = 0.25f * jitter(rng), depth = 0.25f * jitter(rng), seat_y = 0.45f * jitter(rng);
    const float back_h = 0.5f * jitter(rng), leg_r = 0.022f * jitter(rng), th = 0.04f;
    const int n = d.box_subdivisions, s = d.cylinder_segments, r = d.cylinder_rings;
    io::Scene sc;
    sc.format = "generated";
    auto box = [&](const std::string& name, Eigen::Vector3f lo, Eigen::Vector3f hi) {
        sc.parts.push_back(make_box(name, lo, hi, n));
    };
    auto cyl = [&](const std::string& name, Eigen::Vector3f a, Eigen::Vector3f b, float rad) {
        sc.parts.push_back(make_cylinder(name, a, b, rad, s, r));
    };
    const float lx = w - 0.03f, lz = depth - 0.03f;
    box("seat", {-w, seat_y - th, -depth}, {w, seat_y, depth});
    int leg = 0;
    for (float x : {-lx, lx})
        for (float z : {-lz, lz})
            cyl("leg_" + std::to_string(leg++), {x, 0, z}, {x, seat_y - th, z}, leg_r);
    cyl("back_post_0", {-lx, seat_y, -lz}, {-lx, seat_y + back_h, -lz}, leg_r);
    cyl("back_post_1", {lx, seat_y, -lz}, {lx, seat_y + back_h, -lz}, leg_r);
    box("back_top_rail", {-lx, seat_y + back_h - 0.08f, -lz - 0.015f},
        {lx, seat_y + back_h, -lz + 0.015f});
    box("back_bottom_rail", {-lx, seat_y + 0.04f, -lz - 0.012f},
        {lx, seat_y + 0.08f, -lz + 0.012f});
    for (int i = 0; i < 3; ++i) {
        const float x = -lx * 0.5f + lx * 0.5f * i;
        box("back_slat_" + std::to_string(i), {x - 0.025f, seat_y + 0.08f, -lz - 0.008f},
            {x + 0.025f, seat_y + back_h - 0.08f, -lz + 0.008f});
    }
    const float sy = 0.15f;
    cyl("stretcher_front", {-lx, sy, lz}, {lx, sy, lz}, leg_r * 0.6f);
    cyl("stretcher_back", {-lx, sy, -lz}, {lx, sy, -lz}, leg_r * 0.6f);
    cyl("stretcher_left", {-lx, sy, -lz}, {-lx, sy, lz}, leg_r * 0.6f);
    cyl("stretcher_right", {lx, sy, -lz}, {lx, sy, lz}, leg_r * 0.6f);
    for (int side = 0; side < 2; ++side) {
        const float x = side ? w + 0.01f : -w - 0.01f;
        cyl("arm_post_" + std::to_string(side), {x, seat_y, lz * 0.6f},
            {x, seat_y + 0.2f, lz * 0.6f}, leg_r * 0.8f);
        box("armrest_" + std::to_string(side), {x - 0.03f, seat_y + 0.2f, -lz},
            {x + 0.03f, seat_y + 0.23f, lz});
    }
    return sc;
}

}  // namespace partasm::bench
