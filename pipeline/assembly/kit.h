// An assembly kit made ready for a pose provider: the parts as canonical point clouds in
// normalized units with equivalence classes, plus what is needed to turn predicted poses back
// into transforms of the original meshes (docs/assembly.md).
//
// The conventions are those of the dataset records the network is trained on (io/shape_record.h,
// docs/dataset.md "Per shape"): node transforms are applied to the geometry before the frames are
// fitted, canonical frames by pipeline/geometry/canonical_frame.h, scale = largest canonical extent
// over the parts, centre = the centre of the kit's bounding box, points sampled by
// pipeline/geometry/surface_sampling.h (outer surface, farthest-point thinned), equivalence by
// canonical extents. A kit is not assembled, so its record carries no contacts (all zero) and its
// poses are the parts' poses in the kit (canonical -> normalized kit space).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "io/scene.h"
#include "io/shape_record.h"
#include "pipeline/geometry/equivalence.h"
#include "pipeline/geometry/surface_sampling.h"

namespace partasm::pipeline {

struct KitOptions {
    /// Points per part (n). Default 1000 (the network's input size).
    int points = 1000;
    /// Seed of the surface sampling.
    std::uint64_t seed = 0;
    SampleMode sample_mode = SampleMode::outer;
    /// Farthest-point thinning of the samples (the dataset default).
    bool farthest_point = true;
    EquivalenceOptions equivalence;
};

/// Milliseconds per named stage, in the order they ran.
using StageTimings = std::vector<std::pair<std::string, double>>;

struct PreparedKit {
    /// points (P x n x 3, canonical frame, normalized units), normals, equivalence, scale,
    /// centre (kit bounding-box centre, file units), part names and labels; poses = the kit
    /// poses; contacts all zero.
    io::ShapeRecord record;
    /// Per part, 4x4 rigid canonical -> kit scene frame in FILE units (the canonical frame of
    /// the part's geometry where it lies in the kit).
    std::vector<Eigen::Matrix4d> canonical_to_kit;
    /// Bounds of each part in the kit scene frame (file units).
    std::vector<io::Bounds> kit_bounds;
    /// "frames", "sampling", "equivalence".
    StageTimings timings_ms;
    /// Metres per file unit of the kit (io::Scene::unit_scale; 0: the file does not say).
    double unit_scale = 0.0;

    std::size_t part_count() const { return record.part_count(); }
};

/// Prepares a kit. Throws Error(format) for a kit without parts, and the Errors of the stages
/// (geometry: a part without area) with context "part '<name>'".
PreparedKit prepare_kit(const io::Scene& kit, const KitOptions& options = {});

/// The 4x4 transform of a pose row [tx, ty, tz, qw, qx, qy, qz] (x -> R(q) x + t); the
/// quaternion is normalized first.
Eigen::Matrix4d pose_to_matrix(const Eigen::Matrix<float, 1, 7>& pose);
/// The pose row of a rigid 4x4 (qw >= 0).
Eigen::Matrix<float, 1, 7> matrix_to_pose(const Eigen::Matrix4d& m);

/// Kit scene frame -> assembled frame (file units) of part i posed by `pose` (canonical ->
/// normalized assembled space): [R | s t + offset] * canonical_to_kit[i]^-1, s = record.scale.
Eigen::Matrix4d kit_to_assembled(const PreparedKit& kit, std::size_t i,
                                 const Eigen::Matrix<float, 1, 7>& pose,
                                 const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());

}  // namespace partasm::pipeline
