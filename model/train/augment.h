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
// - Part merging: real models group their pieces by material (a chair's four legs and its
//   rails are one metal "part", docs/dataset.md), synth's never do. With probability `merge`
//   per shape, each equivalence class of several parts becomes one part with probability 1/2,
//   then each remaining pair of touching parts is merged with probability 1/4. A merged part's
//   cloud takes its members' points in turn (n in all), its canonical frame is refitted on them
//   by the rule of pipeline/geometry/canonical_frame.h (PCA axes by decreasing variance, signs
//   by the third moment, else by the axis's largest object-space component, right-handed), and
//   the record is renormalized when a merged part is larger than the old scale.
// - Object stretch and mirror: the whole assembled object is mapped by one linear map M of
//   normalized object space, M = diag(s) (s per object axis uniform in [1 - a, 1 + a]: taller,
//   wider, deeper furniture) times, with probability `mirror`, the mirror x -> -x (left-right;
//   +Y stays up, front stays +Z). Every part's posed points x become M x; its canonical frame is
//   refitted on them by the rule above (M turns a part's cloud in a way no rotation of its old
//   frame can describe when the part is not axis-aligned, and a mirror changes handedness), its
//   contacts follow, and the record is renormalized to its old largest extent. Parts of one
//   equivalence class stay congruent under a mirror and nearly so under a small stretch.
// - Thickening: synth's legs and boards are as slender as real wooden furniture's (legs 3-8 % of
//   a table's width), game assets' and toy kits' are two or three times thicker, and a network
//   that never saw such parts places them as something else. With `thicken` = a, each
//   equivalence class, with probability 1/2, has each of its thin canonical axes (extent below
//   0.3 of the part's largest) scaled by a factor uniform in [1, 1 + a], at most to 0.9 of the
//   largest extent: only thickness changes, length and width stay, so every part keeps its place
//   (poses unchanged) and the object its scale; contact points scale alike.
// - Sub-assembly: real kits lack parts every synth family has (a shelving unit with no back
//   panel, a chair with no stretchers), and a network that has only seen complete families
//   collapses on them. With probability `drop` per shape, each equivalence class is removed with
//   probability 1/3 (whole classes: identical parts stay together; at least two parts are left);
//   the rest is a smaller, still correctly assembled object, re-centred on the bounding box of its
//   posed points and renormalized to its largest canonical extent as preprocessing would
//   (docs/dataset.md "Pipeline stages" 4). Unlike PartDrop, the truth follows the new centre.
#pragma once

#include <Eigen/Core>
#include <random>
#include <vector>

#include "io/shape_record.h"

namespace partasm::model {

struct AugmentOptions {
    double flip = 0.0;   ///< probability per part of a frame flip (one of the three, uniformly)
    double scale = 0.0;  ///< per class and axis, scale factor uniform in [1 - scale, 1 + scale]
    double noise = 0.0;  ///< point noise sigma (normalized units)
    double merge = 0.0;  ///< probability per shape of merging parts (above)
    double stretch = 0.0;  ///< per shape and object axis, stretch factor uniform in [1 - a, 1 + a]
    double mirror = 0.0;   ///< probability per shape of mirroring the object about x = 0
    double drop = 0.0;     ///< probability per shape of keeping a sub-assembly (above)
    double thicken = 0.0;  ///< thin axes of half the classes scaled by [1, 1 + thicken] (above)
    bool active() const {
        return flip > 0 || scale > 0 || noise > 0 || merge > 0 || stretch > 0 || mirror > 0 ||
               drop > 0 || thicken > 0;
    }
};

/// `record` with the parts of each group merged into one (groups: disjoint lists of part
/// indices; parts in no group stay as they are, in their order; each merged part takes the place
/// of its group's first member). Equivalence ids are renumbered in order of first appearance,
/// merged parts getting classes of their own.
io::ShapeRecord merge_parts(const io::ShapeRecord& record,
                            const std::vector<std::vector<std::size_t>>& groups);

/// `record` with its assembled object mapped by `m` (an invertible linear map of normalized object
/// space): each part's posed points x become m x in a canonical frame refitted to them, contacts
/// follow, and the record is renormalized to its old largest canonical extent (scale adjusted).
io::ShapeRecord transform_object(const io::ShapeRecord& record, const Eigen::Matrix3d& m);

/// The parts of `record` listed in `keep` (increasing indices, at least one), as a shape of its
/// own: re-centred on the bounding box of their posed points, renormalized so that their largest
/// canonical extent is that of `record`'s clouds, contacts among them kept, equivalence ids
/// renumbered in order of first appearance; `scale` and `centre` updated to match.
io::ShapeRecord keep_parts(const io::ShapeRecord& record, const std::vector<std::size_t>& keep);

/// The augmented copy of `record` (normals, when present, follow the flips; they are dropped
/// when scaled, as training never reads them). Deterministic for a given rng state.
io::ShapeRecord augment_shape(const io::ShapeRecord& record, const AugmentOptions& options,
                              std::mt19937_64& rng);

}  // namespace partasm::model
