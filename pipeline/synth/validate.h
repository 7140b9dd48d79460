// Geometric checks of generated shapes (pipeline/synth): closed and consistently oriented
// parts, declared contacts that really touch, no interpenetration beyond a tolerance, and copy
// groups that agree with an extent-based equivalence relation like the geometry stage's
// (pipeline/geometry/equivalence.h: canonical bounding-box extents within 10%).
//
// Used by the generator itself (shapes whose non-copy parts would be geometrically equivalent
// are re-drawn) and by tests/pipeline/synth_test.cpp.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "io/scene.h"
#include "pipeline/synth/synth.h"

namespace partasm::pipeline::synth {

/// Bounding-box extents of a mesh along its area-weighted principal axes (PCA of the
/// triangles' surface), sorted in decreasing order; mesh units. A cheap stand-in for the
/// geometry stage's canonical extents (pipeline/geometry/canonical_frame.h); for exact copies it
/// gives identical results, as that does.
Eigen::Vector3d principal_extents(const io::Mesh& mesh);

/// Classes of the relation ||e_i - e_j|| / ((||e_i|| + ||e_j||) / 2) < threshold, closed
/// transitively (union-find), ids dense in order of first appearance.
std::vector<int> extent_classes(const std::vector<Eigen::Vector3d>& extents, double threshold);

/// Whether the surfaces of two parts come closer than `distance` (metres), as the contact check
/// of validate_shape measures it: surface probes (vertices and points `spacing` apart on the
/// triangles) of each part against the other's triangles. Stops at the first probe that is
/// close enough; pairs whose boxes are farther apart are not probed.
bool parts_within(const io::Part& a, const io::Part& b, double distance = 1e-3,
                  double spacing = 0.02);

/// Whether the extent classes at `threshold` are exactly the shape's copy groups.
bool copy_groups_match_extents(const SynthShape& shape, double threshold);

struct ValidateOptions {
    /// Declared contacts must come closer than this (metres).
    double contact_tolerance = 1e-3;
    /// Surface points of one part may lie at most this deep inside another (metres).
    double penetration_tolerance = 1e-3;
    /// Pairs that come closer than contact_tolerance must be declared as contacts.
    bool require_declared_contacts = true;
    /// Sample spacing on large triangles for the penetration and distance probes (metres).
    double probe_spacing = 0.02;
};

/// Runs every check on one shape; returns one line per problem found (empty: valid).
std::vector<std::string> validate_shape(const SynthShape& shape,
                                        const ValidateOptions& options = {});

/// Checks only that each part's mesh is closed (every directed edge has exactly one
/// opposite), free of zero-area triangles and outward oriented (positive volume).
/// Returns one line per problem.
std::vector<std::string> check_part_meshes(const SynthShape& shape);

}  // namespace partasm::pipeline::synth
