// Scrambling: turns an assembled model into an assembly kit by moving every part by its own
// random rigid motion; the true kit -> assembled transforms come back with it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "io/scene.h"

namespace partasm::pipeline {

struct ScrambleOptions {
    /// Rotate each part by a uniformly random rotation (about its world bounding-box centre).
    bool rotate = true;
    /// Each part's centre moves by a uniform random offset in a cube of half-side
    /// translation_range * (diagonal of the object's world bounding box).
    double translation_range = 0.5;
    /// Also put the parts in a random order (a kit's file order means nothing; models with
    /// part_order "size", the bundled one among them, do not depend on it, older "dataset"-order
    /// models do: docs/model.md "Part order").
    bool shuffle_order = false;
};

struct ScrambledScene {
    io::Scene kit;  ///< the input with part transforms replaced; meshes unchanged
    /// Per part, 4x4 rigid: kit world -> assembled world, i.e.
    /// scene.parts[i].transform == kit_to_assembled[i] * kit.parts[i].transform.
    std::vector<Eigen::Matrix4d> kit_to_assembled;
};

/// Deterministic for (scene, seed, options): part i's motion comes from a stream derived from
/// seed and i (its index in `scene`), and the shuffled order from one more stream of the seed.
ScrambledScene scramble_scene(const io::Scene& scene, std::uint64_t seed,
                              const ScrambleOptions& options = {});

}  // namespace partasm::pipeline
