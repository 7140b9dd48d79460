// The symmetric Chamfer distance of two small point clouds, by brute force: what template
// retrieval compares a kit part with its template part by (model/engine/template_library.h,
// orientation and the shapes in the ranking) and what in-process mirror slots choose a part's
// signs by (pipeline/geometry/mirror_completion.h); and their gap, the closest two points, which
// in-process retrieval finds a part's neighbour and a floating part by (model/engine/retrieval.h).
// For a few dozen points; the training loss and the metrics have their own batched kernels
// (model/train/chamfer.h). The scan runs on the clouds' coordinates as three arrays, in a kernel
// compiled for AVX-512, AVX2 and baseline x86-64 and chosen from the CPU's own flags; every one
// gives the same values, those of a row-by-row Eigen scan.
#pragma once

#include <Eigen/Core>

namespace partasm::pipeline {

/// Mean squared distance from each point of `a` to its nearest in `b`, plus the same from `b` to
/// `a` (squared-distance Chamfer, REFERENCE.md "Metrics"). O(|a| |b|). Both clouds non-empty.
double cloud_chamfer(const Eigen::MatrixX3f& a, const Eigen::MatrixX3f& b);

/// The smallest squared distance between a point of `a` and a point of `b` (infinity when either
/// is empty). O(|a| |b|).
float cloud_gap_squared(const Eigen::MatrixX3f& a, const Eigen::MatrixX3f& b);

}  // namespace partasm::pipeline
