// The 24 rotations that map the coordinate axes onto themselves (signed permutation matrices of
// determinant 1): what refinement snaps a rotation to (pipeline/assembly/refine.h) and what
// template retrieval turns a kit part by (model/engine/template_library.h, RetrievalOptions::orient).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace partasm::pipeline {

/// The 24 axis-aligned rotations, the identity first, in a fixed order (permutations of the axes
/// in lexicographic order, for each the sign patterns in binary order).
const std::vector<Eigen::Matrix3d>& axis_rotations();

}  // namespace partasm::pipeline
