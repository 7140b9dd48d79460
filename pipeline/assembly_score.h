// Choosing one of several candidate assemblies without ground truth (`partasm assemble
// --samples K`, docs/assembly.md "Choosing a sample").
//
// Each candidate is scored on the kit's canonical point clouds posed by its poses (normalised
// units): parts in contact (the reference's contact test on point sets: minimum squared distance
// below ContactOptions::squared_distance_threshold), parts that interpenetrate (probe points of
// one part lying inside another, judged by the outward normal of the nearest point of the
// other part), and the connected components of the contact graph (a floating part makes a
// second component).
#pragma once

#include <vector>

#include "io/shape_record.h"
#include "pipeline/assembly_kit.h"

namespace partasm::pipeline {

/// How candidates are ranked after their defects (interpenetrating pairs + extra components).
enum class SelectionRule {
    defects_only,           ///< fewest defects; among equals the lowest sample (zero noise first)
    defects_then_contacts,  ///< fewest defects, then most contact pairs, then least inside fraction
};

struct SelectionOptions {
    /// Ranking rule. Default defects_only: on the synth validation split it kept PA at the
    /// zero-noise sample's level, where ranking by contacts picked worse samples
    /// (docs/assembly.md "Choosing a sample").
    SelectionRule rule = SelectionRule::defects_only;
    /// Probe points per part (the first ones of each cloud: farthest-point order spreads them).
    int probe_points = 256;
    /// A probe counts as inside another part when it lies more than this far (normalised units)
    /// behind the nearest point of that part along its outward normal.
    double penetration_depth = 0.005;
    /// Two parts interpenetrate when more than this fraction of either one's probes is inside
    /// the other.
    double penetration_fraction = 0.02;
    /// Contact threshold on squared point-set distance, normalised units (reference: 1e-3,
    /// pipeline/contacts.h).
    double contact_threshold = 1e-3;
};

struct AssemblyScore {
    int penetrating_pairs = 0;  ///< unordered part pairs that interpenetrate
    int contact_pairs = 0;      ///< unordered part pairs in contact
    int components = 0;         ///< connected components of the contact graph (1 = all connected)
    double inside_fraction = 0.0;  ///< mean over parts of the largest fraction of its probes inside one other part
    /// penetrating_pairs + (components - 1): what the rule minimises first.
    int defects() const { return penetrating_pairs + (components > 0 ? components - 1 : 0); }
};

/// Scores one candidate (P x 7 poses of the kit's parts). Needs record.normals.
AssemblyScore score_assembly(const PreparedKit& kit, const io::PoseMatrix& poses,
                             const SelectionOptions& options = {});

/// Whether a is better than b: fewer defects, then more contact pairs, then a smaller inside
/// fraction (equal scores: neither).
bool better_assembly(const AssemblyScore& a, const AssemblyScore& b,
                     SelectionRule rule = SelectionRule::defects_then_contacts);

/// Index of the best candidate by better_assembly (the lowest index among equals).
int select_assembly(const std::vector<AssemblyScore>& scores, SelectionRule rule = SelectionOptions{}.rule);

}  // namespace partasm::pipeline
