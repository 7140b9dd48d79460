// One shape -> one ShapeRecord: normalization, per-part sampling, canonical frames,
// ground-truth poses, equivalence classes and contacts (docs/dataset.md, "Per shape").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <functional>
#include <vector>

#include "io/scene.h"
#include "io/shape_record.h"
#include "pipeline/geometry/canonical_frame.h"
#include "pipeline/geometry/contacts.h"
#include "pipeline/geometry/equivalence.h"
#include "pipeline/geometry/surface_sampling.h"

namespace partasm::pipeline {

struct RecordOptions {
    /// Points per part (n). Default 1000, as DGL-Net.
    int points = 1000;
    /// Shapes with more parts are refused (Error(input) in stage "parts"). Default 20.
    std::size_t max_parts = 20;
    /// Seed of this shape's sampling (and contact probes); run_preprocess derives it from the
    /// run's seed and the shape id so that it does not depend on the order of the inputs.
    std::uint64_t seed = 0;
    /// Surface sampling (points and seed above override SampleOptions::points/seed).
    SampleMode sample_mode = SampleMode::outer;
    /// Thin the candidates by farthest-point sampling (true) or take a uniform random subset
    /// (false, as DGL-Net's released data).
    bool farthest_point = true;
    /// Store per-point normals in the record (ShapeRecord::normals).
    bool normals = true;
    EquivalenceOptions equivalence;
    /// Contact threshold and probes (seed overridden by `seed`).
    ContactOptions contacts;
};

/// Builds the record of one assembled shape (the scene as imported: parts in their assembled
/// places). Steps, each a named stage in errors (pipeline/batch/batch_driver.h StageError):
/// "parts" (count check), "frames" (part meshes moved to scene coordinates, canonical frame
/// per part), "normalization" (scale = largest canonical extent over the parts, centre = the
/// centre of the scene's bounding box), "sampling" (n points per part, mapped to the canonical
/// frame and divided by the scale), "pose" (canonical -> normalized object: R = the frame axes,
/// t = (frame origin - centre) / scale, quaternion with qw >= 0), "equivalence" (canonical
/// extents), "contacts" (in the assembled scene, points in part i's canonical frame).
/// The record's shape_id/category/split/source are left for the caller. Deterministic for the
/// same scene and options, whatever the thread count.
io::ShapeRecord build_shape_record(const io::Scene& scene, const RecordOptions& options);

/// The scene with every part's node transform applied to its vertices (and normals) and reset
/// to the identity: frames are fitted to the geometry where it sits, and canonical -> scene
/// stays rigid even for a node transform with scale or shear.
io::Scene bake_transforms(const io::Scene& scene);

/// What a record needs beyond its parts' geometry, kept for the caller.
struct PartRecords {
    io::ShapeRecord record;              ///< everything but contacts (all zero) and the ids
    std::vector<CanonicalFrame> frames;  ///< per part, canonical -> scene
};

/// Runs `f` as the named stage (error context, timing); the default just calls it.
using StageRunner = std::function<void(const char* stage, const std::function<void()>& f)>;

/// The assembly-independent half of build_shape_record, shared with assembly kits
/// (pipeline/assembly/kit.h) so that a kit is prepared exactly as training data is: frames,
/// normalization, sampling, poses (canonical -> normalized scene), equivalence. `baked` must come
/// from bake_transforms. Stages "frames", "normalization", "sampling", "pose", "equivalence"
/// run through `run`.
PartRecords build_part_records(const io::Scene& baked, const RecordOptions& options,
                               const StageRunner& run = {});

}  // namespace partasm::pipeline
