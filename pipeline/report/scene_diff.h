// Comparing two assembled models (or two assembly reports) part by part, for golden tests and
// `partasm diff A.glb B.glb` (docs/golden-tests.md).
//
// Parts are matched by name. For each part present in both: the largest absolute difference of
// the 4x4 part -> scene transforms, a geometry hash of each side's mesh (local frame), and,
// when the two meshes have the same triangles, the largest distance between corresponding
// vertices in the scene frame (which also covers formats that bake transforms into vertices,
// such as OBJ).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/assembly_report.h"
#include "io/scene.h"

namespace partasm::pipeline {

struct SceneDiffOptions {
    /// Largest transform-entry difference and largest scene-frame vertex distance (file units)
    /// that still count as equal. Default 1e-5.
    double tolerance = 1e-5;
};

/// One part present on both sides.
struct PartDiff {
    std::string name;
    int index_a = -1, index_b = -1;  ///< position of the part in each model
    /// max |A_ij - B_ij| over the 4x4 transforms (reports: the kit -> assembled matrices).
    double transform_diff = 0.0;
    std::uint64_t hash_a = 0, hash_b = 0;  ///< geometry_hash of each mesh (0 for reports)
    /// Same triangle index lists and vertex counts (always true for reports).
    bool same_topology = true;
    /// Largest scene-frame distance between corresponding vertices (file units); -1 when the
    /// topologies differ; 0 for reports.
    double vertex_distance = 0.0;
    int class_a = 0, class_b = 0;  ///< reports: equivalence classes (0 for models)
    bool within_tolerance = false;
};

struct SceneDiff {
    std::vector<std::string> only_in_a;  ///< part names, in a's order
    std::vector<std::string> only_in_b;
    std::vector<PartDiff> parts;  ///< in a's order
    bool same_order = true;       ///< the common parts appear in the same order
    double max_transform_diff = 0.0;
    double max_vertex_distance = 0.0;  ///< over parts with the same topology
    /// Reports: whether the "model" fields agree (informational; not part of the verdict).
    bool same_model = true;
    /// Same part names, and every common part within tolerance.
    bool within_tolerance = false;
};

/// FNV-1a 64 of the mesh's vertex and triangle counts, positions (float bits) and triangle
/// indices. Equal meshes give equal hashes on every platform; normals, UVs and materials are
/// not included.
std::uint64_t geometry_hash(const io::Mesh& mesh);

/// Compares two models. A common part is within tolerance when its transform difference is
/// <= tolerance and the hashes agree, or, whatever the hashes, when the topologies agree and
/// the scene-frame vertex distance is <= tolerance.
SceneDiff diff_scenes(const io::Scene& a, const io::Scene& b, const SceneDiffOptions& options = {});

/// Compares two assembly reports: part names, classes (must agree) and matrices (within
/// tolerance); timings are ignored.
SceneDiff diff_assembly_reports(const io::AssemblyReport& a, const io::AssemblyReport& b,
                                const SceneDiffOptions& options = {});

/// The diff as JSON text ({"within_tolerance", "tolerance", "only_in_a", "only_in_b",
/// "same_order", "max_transform_diff", "max_vertex_distance", "parts": [...]}), hashes as
/// 16-digit hex strings.
std::string scene_diff_json(const SceneDiff& diff, const SceneDiffOptions& options);

/// A human-readable summary, one line per differing part plus a verdict line.
std::string scene_diff_text(const SceneDiff& diff, const SceneDiffOptions& options);

}  // namespace partasm::pipeline
