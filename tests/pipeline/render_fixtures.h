// Scenes and image measurements shared by the renderer's tests.
#pragma once

#include <Eigen/Core>
#include <string>

#include "io/image.h"
#include "io/scene.h"

namespace partasm::test {

/// An axis-aligned box part [lo, hi] (scene frame = local frame), 24 vertices with face
/// normals and uvs, 12 counter-clockwise triangles.
inline io::Part make_box_part(const std::string& name, const Eigen::Vector3f& lo,
                              const Eigen::Vector3f& hi) {
    io::Part part;
    part.name = name;
    io::Mesh& m = part.mesh;
    m.positions.resize(24, 3);
    m.normals.resize(24, 3);
    m.uvs.resize(24, 2);
    m.triangles.resize(12, 3);
    // For each axis and sign: the face's 4 corners counter-clockwise seen from outside.
    int v = 0, f = 0;
    for (int axis = 0; axis < 3; ++axis) {
        for (int sign = 0; sign < 2; ++sign) {
            const int u_axis = (axis + 1) % 3, w_axis = (axis + 2) % 3;
            const float corners[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
            for (int k = 0; k < 4; ++k) {
                float a = corners[k][0], b = corners[k][1];
                if (sign == 0) std::swap(a, b);  // flip the winding on the negative side
                Eigen::Vector3f p;
                p[axis] = sign ? hi[axis] : lo[axis];
                p[u_axis] = a > 0.5f ? hi[u_axis] : lo[u_axis];
                p[w_axis] = b > 0.5f ? hi[w_axis] : lo[w_axis];
                Eigen::Vector3f n = Eigen::Vector3f::Zero();
                n[axis] = sign ? 1.0f : -1.0f;
                m.positions.row(v + k) = p.transpose();
                m.normals.row(v + k) = n.transpose();
                m.uvs.row(v + k) << a, b;
            }
            m.triangles.row(f++) << v, v + 1, v + 2;
            m.triangles.row(f++) << v, v + 2, v + 3;
            v += 4;
        }
    }
    return part;
}

/// Pixels whose alpha is at least `min_alpha`, and their bounding box [x0, x1) x [y0, y1).
struct Coverage {
    std::size_t pixels = 0;
    double alpha_sum = 0.0;  ///< sum of alpha / 255 over all pixels (anti-aliased area)
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
};

inline Coverage measure_coverage(const io::Image& image, int min_alpha = 128) {
    Coverage c;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const int a = image.at(x, y)[3];
            c.alpha_sum += a / 255.0;
            if (a < min_alpha) continue;
            ++c.pixels;
            c.x0 = std::min(c.x0, x);
            c.y0 = std::min(c.y0, y);
            c.x1 = std::max(c.x1, x + 1);
            c.y1 = std::max(c.y1, y + 1);
        }
    return c;
}

/// Pixels that are not pure white (for white backgrounds).
inline Coverage measure_non_white(const io::Image& image) {
    Coverage c;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const std::uint8_t* p = image.at(x, y);
            if (p[0] == 255 && p[1] == 255 && p[2] == 255) continue;
            ++c.pixels;
            c.x0 = std::min(c.x0, x);
            c.y0 = std::min(c.y0, y);
            c.x1 = std::max(c.x1, x + 1);
            c.y1 = std::max(c.y1, y + 1);
        }
    return c;
}

}  // namespace partasm::test
