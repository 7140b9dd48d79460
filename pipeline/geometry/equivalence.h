// Geometric-equivalence classes: parts of (nearly) the same shape, which the model treats as
// interchangeable (their predictions are matched to ground truth by assignment).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace partasm::pipeline {

struct EquivalenceOptions {
    /// Two parts are equivalent when ||e1 - e2|| / ((||e1|| + ||e2||) / 2) < threshold, with e
    /// the canonical bounding-box extents (reference: 0.1).
    double threshold = 0.1;
    /// Compare the extents sorted in decreasing order (default), so that two copies whose
    /// near-equal variances ordered their axes differently still match. false: compare them in
    /// axis order, as the reference does.
    bool sort_extents = true;
};

/// Class id per part: the connected components (union-find over all pairs) of the relation
/// above, so the result does not depend on the input order up to renumbering. Ids are
/// 0, 1, ... in order of first appearance. Parts with zero extents are equivalent only to each
/// other. extents[i]: part i's canonical extents (any unit, the same for all parts).
std::vector<int> find_equivalence_classes(const std::vector<Eigen::Vector3d>& extents,
                                          const EquivalenceOptions& options = {});

}  // namespace partasm::pipeline
