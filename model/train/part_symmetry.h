// A part's own symmetries: the proper rotations of its canonical (PCA) frame that permute and
// flip the frame's axes and map the part's points onto themselves within a Chamfer threshold
// (docs/evaluation.md "Symmetry-aware CA"). A box has the four rotations that keep each axis, a
// cylinder about its axis more, a part with three distinct extents and no symmetry only the
// identity. Used by the symmetry-aware connectivity accuracy (batch_metrics.h).
#pragma once

#include <torch/torch.h>

#include <cstdint>

namespace partasm::model {

/// How many proper rotations permute and flip the three axes.
inline constexpr std::int64_t kAxisRotationCount = 24;

/// Those rotations as a 24 x 3 x 3 float tensor (CPU); index 0 is the identity.
torch::Tensor axis_rotations();

/// B x P x 24 bool on points' device: whether rotation g of axis_rotations() maps part (b, i)
/// onto itself, Chamfer(g p, p) < threshold (squared distances, as PA), over the first
/// `probe_points` points of the part (0 = all). The identity is always true; padded slots
/// (mask false) have only the identity. No gradient. Computed on the CPU; each distinct part
/// (its probe points and the threshold, hashed) once per process: later calls with the same
/// part, as eval makes for every noise sample and every in-process copy, read a bounded cache
/// (thread-safe).
torch::Tensor part_symmetries(const torch::Tensor& points, const torch::Tensor& mask,
                              double threshold, std::int64_t probe_points = 128);

}  // namespace partasm::model
