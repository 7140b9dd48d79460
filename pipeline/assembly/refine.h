// Pose refinement between inference and composition (`partasm assemble --refine`, `partasm eval
// --refine`; docs/assembly.md "Refinement").
//
// Predicted poses (canonical -> normalized object space, io/shape_record.h) are adjusted with
// what furniture obeys and the network is never told, on the parts' canonical point clouds:
//   snap      a rotation within snap_degrees of an axis-aligned one (the part's canonical axes
//             along the object's, in any of the 24 ways) becomes that one;
//   contact   a part whose nearest neighbour is nearer than contact_gap but not touching is
//             moved (translation only) by the vector between their closest points, smallest
//             parts first, for a few rounds;
//   symmetry  two parts of one equivalence class placed nearly mirror-wise about the plane x = 0
//             (normalized object space: +Y up, front +Z) are put exactly mirror-wise, and a part
//             alone near that plane is centred on it;
//   floor     parts whose bottom is within floor_gap of the lowest part's bottom are lowered or
//             raised onto it.
// Deterministic (no randomness, no thread-count dependence).
#pragma once

#include <string>
#include <vector>

#include "io/shape_record.h"

namespace partasm::pipeline {

struct RefineOptions {
    bool snap = true;
    /// Largest rotation angle (degrees) between a predicted rotation and the nearest axis-aligned
    /// one for it to snap.
    double snap_degrees = 10.0;
    bool contact = true;
    /// Parts nearer than this (normalized units, between their closest points) are meant to touch.
    double contact_gap = 0.06;
    /// Parts nearer than this already touch and are left alone (sqrt of the reference's contact
    /// threshold 1e-3 on squared distance is 0.032; half of that).
    double contact_touch = 0.016;
    int contact_rounds = 2;
    bool symmetry = true;
    /// Mirror pairs: |mirror(t_i) - t_k| below this (normalized units); a lone part: |x| below
    /// half.
    double symmetry_tolerance = 0.04;
    bool floor = true;
    /// Parts whose lowest point is within this of the object's lowest point reach it.
    double floor_gap = 0.04;
    /// Points per part used (the first ones of each cloud: farthest-point order spreads them).
    int points = 128;

    bool any() const { return snap || contact || symmetry || floor; }
};

/// What a refinement changed: parts snapped, moved to close a contact, made symmetric, put on the
/// floor.
struct RefineSummary {
    int snapped = 0, contacts_closed = 0, symmetrized = 0, floored = 0;
};

/// The refined poses of `record`'s parts (record.points: canonical clouds; record.equivalence).
io::PoseMatrix refine_poses(const io::ShapeRecord& record, const io::PoseMatrix& poses,
                            const RefineOptions& options = {}, RefineSummary* summary = nullptr);

/// The options with exactly the steps named in `steps` ("snap,contact,symmetry,floor", any subset,
/// any order; "none" or "" for none) switched on and the rest of `base` kept. Throws Error(usage)
/// naming an unknown step.
RefineOptions with_refine_steps(const std::string& steps, RefineOptions base = {});

/// The steps switched on, comma-separated in the canonical order ("snap,contact,symmetry,floor"),
/// or "none".
std::string refine_steps_text(const RefineOptions& options);

}  // namespace partasm::pipeline
