// Choosing one of several candidate assemblies without ground truth (`partasm assemble
// --samples K --select RULE`, docs/assembly.md "Choosing a sample").
//
// Each candidate is scored on the kit's canonical point clouds posed by its poses (normalized
// units): parts in contact (the reference's contact test on point sets: minimum squared distance
// below ContactOptions::squared_distance_threshold), parts that interpenetrate (probe points of
// one part lying inside another, judged by the outward normal of the nearest point of the
// other part), the connected components of the contact graph (a floating part makes a second
// component), the gaps between parts and the depth of the deepest penetration (distances, for
// the refinement's before and after: issue 18's "gaps, penetration depth"), and the mirror
// asymmetry of the assembled shape (furniture is left-right symmetric). Across candidates,
// `agreement` measures how many of the other candidates put each part (or a part geometrically
// equivalent to it) in the same place, within the part accuracy threshold: a consensus over the
// samples.
#pragma once

#include <string>
#include <vector>

#include "io/shape_record.h"
#include "pipeline/assembly/kit.h"

namespace partasm::pipeline {

/// How one candidate is chosen. Measured on the synth validation and test splits with the
/// bundled model (docs/assembly.md "Choosing a sample"): none beats the zero-noise candidate by
/// more than the noise of the measurement; `symmetry` is the only one that is not measurably
/// worse, the others are 1-2 points of PA worse on the test split.
enum class SelectionRule {
    symmetry,      ///< "symmetry": candidate 0 unless another is clearly more mirror-symmetric
    defects_only,  ///< "defects": fewest defects; among equals the lowest candidate
    defects_then_contacts,  ///< "contacts": fewest defects, then most contact pairs, then least
                            ///< inside fraction
    consensus,  ///< "consensus": most agreement with the other candidates, then fewest defects
};

struct SelectionOptions {
    /// Ranking rule (default symmetry: see SelectionRule).
    SelectionRule rule = SelectionRule::symmetry;
    /// Probe points per part (the first ones of each cloud: farthest-point order spreads them).
    int probe_points = 256;
    /// A probe counts as inside another part when it lies more than this far (normalized units)
    /// behind the nearest point of that part along its outward normal.
    double penetration_depth = 0.005;
    /// Two parts interpenetrate when more than this fraction of either one's probes is inside
    /// the other.
    double penetration_fraction = 0.02;
    /// Contact threshold on squared point-set distance, normalized units (reference: 1e-3,
    /// pipeline/geometry/contacts.h).
    double contact_threshold = 1e-3;
    /// Points per part in the mirror-asymmetry measure (the first ones of each cloud).
    int symmetry_points = 64;
    /// symmetry rule: another candidate replaces candidate 0 only when its log(asymmetry +
    /// symmetry_floor) is lower by more than this (0.3: about 26 % less asymmetric). Chosen on
    /// the synth validation split, among 0, 0.1, 0.2 and 0.3.
    double symmetry_margin = 0.3;
    /// Floor added to the asymmetry before the logarithm (squared normalized units): below it,
    /// differences are sampling noise.
    double symmetry_floor = 1e-4;
    /// Points per part in the agreement test (the first ones of each cloud).
    int agreement_points = 64;
    /// Two placements of a part agree when the Chamfer distance (sum of the two mean squared
    /// nearest distances) between its points under the two poses is below this: the PA
    /// threshold tau_p, so agreement reads as "part accuracy measured against another sample".
    double agreement_threshold = 0.01;
};

struct AssemblyScore {
    int penetrating_pairs = 0;  ///< unordered part pairs that interpenetrate
    int contact_pairs = 0;      ///< unordered part pairs in contact
    int components = 0;         ///< connected components of the contact graph (1 = all connected)
    double inside_fraction =
        0.0;  ///< mean over parts of the largest fraction of its probes inside one other part
    /// Mean squared distance (normalized units) from the assembled probe points mirrored in the
    /// plane x = 0 (normalized object space: +Y up, front +Z) to the nearest probe point: 0 for
    /// a left-right symmetric assembly.
    double asymmetry = 0.0;
    /// Fraction of (part, other candidate) pairs where the other candidate placed that part, or
    /// one of its equivalence class, within SelectionOptions::agreement_threshold of where this
    /// candidate placed it. Set by score_candidates; 0 for a single candidate.
    double agreement = 0.0;
    /// Mean over parts of the distance (normalized units) from each part's points to the
    /// nearest point of any other part: about the sampling spacing when every part touches
    /// another, larger when parts float apart. 0 for a single part.
    double mean_gap = 0.0;
    /// The largest of those distances: how far the most isolated part is from the rest.
    double max_gap = 0.0;
    /// How deep (normalized units) the deepest probe counted inside another part lies behind
    /// that part's surface (SelectionOptions::penetration_depth and up); 0 when none is inside.
    double max_penetration = 0.0;
    /// penetrating_pairs + (components - 1): what the defects rules minimise first.
    int defects() const { return penetrating_pairs + (components > 0 ? components - 1 : 0); }
};

/// Scores one candidate (P x 7 poses of the kit's parts). Needs record.normals. agreement stays 0.
AssemblyScore score_assembly(const PreparedKit& kit, const io::PoseMatrix& poses,
                             const SelectionOptions& options = {});

/// Scores every candidate (score_assembly, with the part trees built once) and, with
/// `agreement`, fills in their agreement with each other (what the consensus rule needs; it
/// costs about as much as the rest of the scoring).
std::vector<AssemblyScore> score_candidates(const PreparedKit& kit,
                                            const std::vector<io::PoseMatrix>& candidates,
                                            const SelectionOptions& options = {},
                                            bool agreement = true);

/// Whether a is better than b under `rule`, with no preference for either index (equal scores:
/// neither). symmetry: lower asymmetry; select_assembly adds the margin for candidate 0.
bool better_assembly(const AssemblyScore& a, const AssemblyScore& b,
                     SelectionRule rule = SelectionRule::defects_then_contacts);

/// Index of the candidate `rule` keeps (the lowest index among equals; for symmetry, candidate
/// 0 unless another beats it by options.symmetry_margin).
int select_assembly(const std::vector<AssemblyScore>& scores,
                    SelectionRule rule = SelectionOptions{}.rule,
                    const SelectionOptions& options = {});

/// "symmetry", "defects", "contacts", "consensus" (the names of `--select`).
const char* to_string(SelectionRule rule);
/// Inverse of to_string. Throws Error(usage) naming the valid names.
SelectionRule parse_selection_rule(const std::string& name);
/// Every rule, the default first.
std::vector<SelectionRule> all_selection_rules();

}  // namespace partasm::pipeline
