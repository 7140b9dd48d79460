// A part's mirror symmetries in its canonical frame: DGL-Net's `sym` (P x 3), one flag per
// canonical axis, 1 when mirroring the part's points in that axis (x -> -x about the frame's
// origin) maps the cloud onto itself.
#pragma once

#include <array>

#include "io/shape_record.h"

namespace partasm::pipeline {

/// Tolerance of reflection_symmetry(): the squared-distance Chamfer distance (REFERENCE.md
/// "Metrics") between the points and their mirror image must be below
/// (kReflectionTolerance * the points' bounding-box diagonal)^2. 0.05: twice the spacing of
/// 1000 farthest-point samples on a box-like part, so that sampling alone never breaks a
/// symmetry, while a part half of which is missing on one side (an L bracket) is not symmetric.
inline constexpr double kReflectionTolerance = 0.05;

/// Per canonical axis, whether `points` (n x 3, a part in its canonical frame) are mirror
/// symmetric in it. Empty clouds are symmetric in every axis. O(n^2) per axis.
std::array<bool, 3> reflection_symmetry(const io::PointMatrix& points);

}  // namespace partasm::pipeline
