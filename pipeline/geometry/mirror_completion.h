// Where a part to place goes when a twin of it is already placed: furniture is built mirror
// symmetric (a left arm and a right one, four legs at the corners of a box), so the placed
// parts themselves say where the missing twin stands. The planes x_a = c (a the x, y or z axis
// of the object frame) across which the placed parts map onto placed parts of their own
// equivalence class are found; a twin mirrored across such a plane (or across two of them) that
// lands where no twin stands yet is a free slot, and the part to place takes the free slot
// nearest to where a prediction put it, with the mirrored twin's rotation. Used by in-process
// assembly (model/engine/retrieval.h, `assemble --fixed`); docs/model.md "Mirror slots".
#pragma once

#include <vector>

#include "io/shape_record.h"

namespace partasm::pipeline {

struct MirrorCompletionOptions {
    /// Normalized units: how near a mirrored placed part must come to a placed part of its class
    /// for a plane to count it, and how near a slot may come to a placed twin (or to a slot
    /// already taken) before it is no longer free. 0.05: half the position error that the PA
    /// threshold (Chamfer 0.01) allows.
    double tolerance = 0.05;
    /// A plane counts when at least this fraction of the placed parts (and at least two) map
    /// onto placed parts of their class across it (a part onto itself, as a seat does, or onto
    /// a twin). 0.6: chosen on the val splits with RetrievalOptions::mirror_support (docs/model.md
    /// "Mirror slots"); 0.9 leaves most leave-one-out kits without a plane (their one missing
    /// part's twin maps onto nothing), 0.3 lets planes through that a few parts happen to share.
    double min_support = 0.6;
    /// How far (normalized units) a free slot may lie from the predicted position and still be
    /// taken; 0 takes the nearest free slot however far.
    double reach = 0.0;
    /// Points per part compared when the mirrored twin's rotation is chosen.
    int points = 64;
};

/// A plane x_axis = offset in the object frame, and how many placed parts map onto placed parts
/// of their equivalence class across it.
struct MirrorPlane {
    int axis = 0;
    double offset = 0.0;
    int support = 0;
};

/// The planes (at most one per axis, the best supported) across which the placed parts of `r`
/// (placed[i] true: r.poses row i is where part i stands) mirror onto each other, as
/// MirrorCompletionOptions counts them.
std::vector<MirrorPlane> mirror_planes(const io::ShapeRecord& r, const std::vector<bool>& placed,
                                       const MirrorCompletionOptions& options = {});

/// Moves each part to place (placed[i] false) that has a placed twin onto the free mirror slot
/// nearest to where `poses` (P x 7, the prediction; rows of placed parts are left alone) puts it,
/// with the rotation of its twin mirrored, the part's own canonical mirror chosen by Chamfer.
/// Parts without a placed twin, or without a free slot within reach, keep their predicted pose.
/// Returns how many parts moved.
int complete_by_mirror(const io::ShapeRecord& r, const std::vector<bool>& placed,
                       io::PoseMatrix& poses, const MirrorCompletionOptions& options = {});

}  // namespace partasm::pipeline
