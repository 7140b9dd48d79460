// Surface sampling of parts: isotropic random lines through each part's bounding box, cast
// with Embree 3, whose hits are uniformly distributed over the surface area (Cauchy-Crofton),
// thinned to exactly n points by farthest-point sampling
// (pipeline/geometry/farthest_point_sampling.h).
//
// Determinism: the result depends only on the mesh, the options and the seed; never on the
// thread count (rays are generated in fixed blocks from counter-based random streams and
// gathered in block order). docs/geometry.md describes the method and its limits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "io/scene.h"

namespace partasm::pipeline {

/// Which surface the samples come from.
enum class SampleMode {
    /// Every intersection along every line: uniform over all surface area, including interior
    /// faces and hidden inner geometry.
    all,
    /// Only the first and last intersection along each line: surface reachable from outside
    /// the part. Interior duplicate faces and enclosed geometry are never sampled; deep
    /// concavities are sampled less densely than exposed surface (they are occluded for
    /// some line directions).
    outer,
};

/// Parses "all" / "outer"; throws Error(usage) otherwise.
SampleMode parse_sample_mode(const std::string& text);
const char* to_string(SampleMode mode);

struct SampleOptions {
    /// Points per part after farthest-point sampling (exactly this many are returned). >= 1.
    int points = 1000;
    SampleMode mode = SampleMode::outer;
    /// Seed of the whole run; part i of a scene uses part_seed(seed, i).
    std::uint64_t seed = 0;
    /// Candidate hits gathered before farthest-point sampling, as a multiple of `points`.
    int oversampling = 8;
    /// Most lines cast per part (in blocks of 256) while gathering candidates. A part that gets
    /// fewer than `points` hits from them (a degenerate sliver) falls back to area-weighted
    /// triangle sampling.
    int max_lines = 1 << 20;
    /// false: skip farthest-point sampling and return the first `points` candidates (a uniform
    /// random subset of the surface), as the reference data set does.
    bool farthest_point = true;
};

/// Where the time of sample_part went (wall-clock seconds of each stage of this part; the
/// stages of one part run one after the other, the line casting itself in parallel). For
/// benchmarks and logs; never part of any output.
struct SampleTimings {
    double bvh_build_s = 0.0;    ///< Embree scene (BVH) build
    double rays_s = 0.0;         ///< line casting and hit collection (or the fallback sampling)
    double fps_s = 0.0;          ///< farthest-point sampling (or taking the first n)
    std::size_t candidates = 0;  ///< candidate points gathered before thinning
};

/// Samples of one part. Row k of points and normals belong together.
struct PartSamples {
    io::MatrixX3f points;   ///< n x 3, the part's LOCAL mesh frame (Part::mesh), file units
    io::MatrixX3f normals;  ///< n x 3 unit normals, local frame (see docs/geometry.md for sign)
    /// True when the part got too few ray hits and was sampled by triangle area instead.
    bool used_fallback = false;
    SampleTimings timings;
};

/// Samples one part's surface. Normals: in `outer` mode they face the side the line came from
/// (outwards, whatever the triangle winding); in `all` mode and in the fallback they follow the
/// triangle winding (counter-clockwise = front).
/// Throws Error(geometry) "part '<name>': zero surface area" for a part without area (or
/// without triangles), Error(usage) for options out of range.
PartSamples sample_part(const io::Part& part, const SampleOptions& options);

/// Samples every part of a scene, in parallel over parts (TBB; pipeline/batch/parallel.h sets the
/// thread count). Element i belongs to scene.parts[i] and used seed part_seed(options.seed, i).
/// Errors name the part and come from the lowest failing part index.
std::vector<PartSamples> sample_parts(const io::Scene& scene, const SampleOptions& options);

/// The seed part `index` of a scene is sampled with (a SplitMix64 mix of both).
std::uint64_t part_seed(std::uint64_t seed, std::size_t index);

/// Area-weighted random triangle sampling (the fallback, also used as a reference in tests):
/// `count` points uniform over the mesh area with winding normals, local frame.
/// Throws Error(geometry) "zero surface area" when the mesh has no area.
PartSamples sample_triangles_uniform(const io::Mesh& mesh, int count, std::uint64_t seed);

}  // namespace partasm::pipeline
