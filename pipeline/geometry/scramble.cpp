// Scrambling an assembled model into a kit (docs/geometry.md, "Scrambling").
#include "pipeline/geometry/scramble.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "pipeline/random.h"

namespace partasm::pipeline {

namespace {

// Uniform random rotation from three uniforms (Shoemake, "Uniform random rotations", 1992).
Eigen::Matrix3d random_rotation(Random& rng) {
    const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    const double t1 = 2.0 * std::numbers::pi * u2, t2 = 2.0 * std::numbers::pi * u3;
    const Eigen::Quaterniond q(b * std::cos(t2), a * std::sin(t1), a * std::cos(t1),
                               b * std::sin(t2));
    return q.normalized().toRotationMatrix();
}

Eigen::Matrix4d rigid_inverse(const Eigen::Matrix4d& m) {
    Eigen::Matrix4d inv = Eigen::Matrix4d::Identity();
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    inv.topLeftCorner<3, 3>() = r.transpose();
    inv.topRightCorner<3, 1>() = -r.transpose() * m.topRightCorner<3, 1>();
    return inv;
}

}  // namespace

ScrambledScene scramble_scene(const io::Scene& scene, std::uint64_t seed,
                              const ScrambleOptions& options) {
    ScrambledScene out;
    out.kit = scene;
    const double diagonal = io::world_bounds(scene).size().norm();
    const double range = options.translation_range * diagonal;
    out.kit_to_assembled.reserve(scene.parts.size());
    for (std::size_t i = 0; i < scene.parts.size(); ++i) {
        Random rng(mix64(seed) ^ 0x5C7A3B1Eull, i);
        const Eigen::Matrix3d r =
            options.rotate ? random_rotation(rng) : Eigen::Matrix3d::Identity();
        const Eigen::Vector3d offset(rng.uniform(-range, range), rng.uniform(-range, range),
                                     rng.uniform(-range, range));
        const Eigen::Vector3d c = io::world_bounds(scene.parts[i]).center();
        // assembled -> kit: rotate about the part's centre, then move the centre by offset.
        Eigen::Matrix4d motion = Eigen::Matrix4d::Identity();
        motion.topLeftCorner<3, 3>() = r;
        motion.topRightCorner<3, 1>() = c + offset - r * c;
        out.kit.parts[i].transform = motion * scene.parts[i].transform;
        out.kit_to_assembled.push_back(rigid_inverse(motion));
    }
    if (options.shuffle_order) {
        Random rng(mix64(seed) ^ 0x0DE5A1B7ull);
        for (std::size_t k = out.kit.parts.size(); k > 1; --k) {
            const std::size_t j = std::size_t(rng.next() % k);
            std::swap(out.kit.parts[k - 1], out.kit.parts[j]);
            std::swap(out.kit_to_assembled[k - 1], out.kit_to_assembled[j]);
        }
    }
    return out;
}

}  // namespace partasm::pipeline
