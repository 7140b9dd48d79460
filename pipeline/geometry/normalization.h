// Object normalization: one scale per object, computed from its parts alone, so that it is
// the same for an assembled object and for the scrambled kit made of its parts.
//
// partasm uses the reference convention (DGL-Net, ../shared/REFERENCE.md): the scale is the
// largest canonical bounding-box extent over all parts. Canonical extents do not change under
// rigid motions of a part, so the scale of a kit equals the scale of the assembled object.
// Normalized units = file units / object_scale. docs/geometry.md gives the reasons.
#pragma once

#include <vector>

#include "io/scene.h"
#include "pipeline/geometry/canonical_frame.h"

namespace partasm::pipeline {

/// The largest entry of any frame's extents (file units). Throws Error(geometry) when there
/// are no frames or every extent is zero.
double object_scale(const std::vector<CanonicalFrame>& frames);

/// Fits every part's canonical frame (parallel over parts) and returns object_scale of them.
double object_scale(const io::Scene& scene);

/// Canonical frames of all parts of a scene, parallel over parts; errors name the part.
std::vector<CanonicalFrame> fit_canonical_frames(const io::Scene& scene,
                                                 const CanonicalFrameOptions& options = {});

/// The scene with every part's mesh moved into its canonical frame and divided by `scale`,
/// its transform set to canonical -> scene with the translation divided by `scale` (so the
/// object looks as before, in normalized units). frames[i] belongs to scene.parts[i].
io::Scene normalize_scene(const io::Scene& scene, const std::vector<CanonicalFrame>& frames,
                          double scale);

}  // namespace partasm::pipeline
