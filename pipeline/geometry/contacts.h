// Contacts between the parts of an assembled object (ground truth for the CA metric).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "io/scene.h"
#include "pipeline/geometry/canonical_frame.h"

namespace partasm::pipeline {

struct ContactOptions {
    /// Parts i, j touch when the minimum squared distance between their surfaces is below this,
    /// in normalized units (file units / scale). Reference: 1e-3.
    double squared_distance_threshold = 1e-3;
    /// Surface probe points per part (area-weighted, plus the vertices) whose distance to the
    /// other part's triangles is queried in a CGAL AABB tree.
    int probe_points = 2048;
    /// Seed of the probe sampling.
    std::uint64_t seed = 0;
};

/// One ordered contact pair.
struct Contact {
    int i = -1;  ///< part index
    int j = -1;  ///< the part it touches
    /// The point of part i's surface closest to part j, in part i's CANONICAL frame
    /// (frames[i]) in NORMALISED units (canonical file-unit coordinates / scale).
    Eigen::Vector3d point_i = Eigen::Vector3d::Zero();
    /// Minimum squared distance between the two surfaces, normalized units.
    double squared_distance = 0.0;
};

/// Finds all parts in contact in an assembled scene: both ordered pairs (i, j) and (j, i) for
/// every touching pair, sorted by (i, j). frames[i] is part i's canonical frame
/// (fit_canonical_frame of scene.parts[i].mesh), scale the object scale (object_scale).
/// Pairs whose world boxes are farther apart than the threshold are skipped without queries.
/// Parallel over pairs; the result does not depend on the thread count.
std::vector<Contact> find_contacts(const io::Scene& scene,
                                   const std::vector<CanonicalFrame>& frames, double scale,
                                   const ContactOptions& options = {});

}  // namespace partasm::pipeline
