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
//   align     parts of one equivalence class whose centres nearly agree along an object axis
//             (a chair's legs in height, a bookcase's shelves in width and depth, a bed's slats
//             in width and height) are given exactly the same coordinate along it: along each
//             axis the class's centres, sorted, are split into runs no wider than align_tolerance
//             (first to last) nor than half the smallest extent of their members along that axis
//             (so that class mates are never moved onto each other), and each run of two or more
//             takes its mean;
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
    /// one for it to snap. 30 chosen on the synth val split among 5-30.
    double snap_degrees = 30.0;
    bool contact = true;
    /// Parts nearer than this (normalized units, between their closest points) are meant to touch.
    double contact_gap = 0.06;
    /// Parts nearer than this already touch and are left alone (sqrt of the reference's contact
    /// threshold 1e-3 on squared distance is 0.032; half of that).
    double contact_touch = 0.016;
    int contact_rounds = 2;
    bool symmetry = true;
    /// Mirror pairs: |mirror(t_i) - t_k| below this (normalized units); a lone part: |x| below
    /// half. 0.16 chosen on the synth val split among 0.04-0.24 (docs/assembly.md).
    double symmetry_tolerance = 0.16;
    bool align = true;
    /// Class mates' centres within this along an axis (normalized units: the width of a run,
    /// first to last in sorted order) share that coordinate. 0.08 chosen on the synth val split
    /// among 0.02-0.16.
    double align_tolerance = 0.08;
    bool floor = true;
    /// Parts whose lowest point is within this of the object's lowest point reach it.
    double floor_gap = 0.04;
    /// Points per part used (the first ones of each cloud: farthest-point order spreads them).
    int points = 128;

    bool any() const { return snap || contact || symmetry || align || floor; }
};

/// What a refinement changed: parts snapped, moved to close a contact, made symmetric, put on the
/// floor.
struct RefineSummary {
    int snapped = 0, contacts_closed = 0, symmetrized = 0, aligned = 0, floored = 0;
};

/// The refined poses of `record`'s parts (record.points: canonical clouds; record.equivalence).
io::PoseMatrix refine_poses(const io::ShapeRecord& record, const io::PoseMatrix& poses,
                            const RefineOptions& options = {}, RefineSummary* summary = nullptr);

/// The options with exactly the steps named in `steps` ("snap,contact,symmetry,align,floor", any subset,
/// any order; "none" or "" for none) switched on and the rest of `base` kept. Throws Error(usage)
/// naming an unknown step.
RefineOptions with_refine_steps(const std::string& steps, RefineOptions base = {});

/// The steps switched on, comma-separated in the canonical order
/// ("snap,contact,symmetry,align,floor"),
/// or "none".
std::string refine_steps_text(const RefineOptions& options);

}  // namespace partasm::pipeline
