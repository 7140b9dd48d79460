// Scenes and image measurements shared by the renderer's tests.
#pragma once

#include <Eigen/Core>
#include <string>

#include "io/image.h"
#include "io/scene.h"

#include "tests/support/fixtures.h"

namespace partasm::test {

/// An axis-aligned box part [lo, hi] (scene frame = local frame): make_box's 24 vertices with
/// face normals and uvs, 12 counter-clockwise triangles.
inline io::Part make_box_part(const std::string& name, const Eigen::Vector3f& lo,
                              const Eigen::Vector3f& hi) {
    io::Part part;
    part.name = name;
    part.mesh = make_box(hi - lo);
    const Eigen::RowVector3f centre = (0.5f * (lo + hi)).transpose();
    part.mesh.positions.rowwise() += centre;
    return part;
}

/// Pixels whose alpha is at least `min_alpha`, and their bounding box [x0, x1) x [y0, y1).
struct Coverage {
    std::size_t pixels = 0;
    double alpha_sum = 0.0;  ///< sum of alpha / 255 over all pixels (anti-aliased area)
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
};

/// Coverage of the pixels for which `counts(pixel)` is true.
template <class Pred>
Coverage measure_pixels(const io::Image& image, Pred counts) {
    Coverage c;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const std::uint8_t* p = image.at(x, y);
            c.alpha_sum += p[3] / 255.0;
            if (!counts(p)) continue;
            ++c.pixels;
            c.x0 = std::min(c.x0, x);
            c.y0 = std::min(c.y0, y);
            c.x1 = std::max(c.x1, x + 1);
            c.y1 = std::max(c.y1, y + 1);
        }
    return c;
}

inline Coverage measure_coverage(const io::Image& image, int min_alpha = 128) {
    return measure_pixels(image, [min_alpha](const std::uint8_t* p) { return p[3] >= min_alpha; });
}

/// Pixels that are not pure white (for white backgrounds).
inline Coverage measure_non_white(const io::Image& image) {
    return measure_pixels(
        image, [](const std::uint8_t* p) { return !(p[0] == 255 && p[1] == 255 && p[2] == 255); });
}

}  // namespace partasm::test
