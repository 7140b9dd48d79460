// Label-preserving augmentations of training shapes (docs/model.md, "Augmentations").
//
// Each returns a new record whose points, poses and contacts still describe one correctly
// assembled object: x_norm = R(q) c + t holds for every transformed point.
// - Frame flip: a part's canonical frame is fixed by PCA up to the signs of its axes; the sign
//   rule (third moments) is arbitrary for near-symmetric parts, so a real kit's part may come in
//   any of the four proper sign choices. With F = one of diag(1,-1,-1), diag(-1,1,-1),
//   diag(-1,-1,1): c' = F c, R' = R F (F = F^-1), contact points c' = F c.
// - Scale jitter: the canonical axes of every part of one equivalence class are scaled by the
//   same factors s (uniform in [1 - a, 1 + a] per axis): c' = S c, poses unchanged, contact
//   points scaled alike. Identical parts stay identical.
// - Surface noise: Gaussian noise of sigma on every point (contact points unchanged).
#pragma once

#include <random>

#include "io/shape_record.h"

namespace partasm::model {

struct AugmentOptions {
    double flip = 0.0;   ///< probability per part of a frame flip (one of the three, uniformly)
    double scale = 0.0;  ///< per class and axis, scale factor uniform in [1 - scale, 1 + scale]
    double noise = 0.0;  ///< point noise sigma (normalized units)
    bool active() const { return flip > 0 || scale > 0 || noise > 0; }
};

/// The augmented copy of `record` (normals, when present, follow the flips; they are dropped
/// when scaled, as training never reads them). Deterministic for a given rng state.
io::ShapeRecord augment_shape(const io::ShapeRecord& record, const AugmentOptions& options, std::mt19937_64& rng);

}  // namespace partasm::model
