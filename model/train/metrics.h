// Evaluation metrics of part assembly, REFERENCE.md "Metrics" (all distances squared Euclidean):
// shape Chamfer distance (SCD), part accuracy (PA) and connectivity accuracy (CA). Used by the
// validation pass of `partasm train` and by `partasm eval`. Public header: no torch types.
//
// Conventions (docs/model.md, "Metrics"):
// - Before scoring, predictions inside each equivalence class of >= 2 parts are matched to the
//   ground-truth slots by a linear assignment on per-part Chamfer (as the reference does).
// - SCD averages over the real parts' points (NOT the reference's 20 padded slots, which scales
//   its SCD by about P/20).
// - PA: MetricTotals reports both the reference's pooled PA (correct parts / all parts) and the
//   per-shape mean; CA pools ordered contact pairs over the whole set. CA sym: the same, a
//   contact point allowed to move to its image under a symmetry of its part.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

#include "io/shape_record.h"

namespace partasm::model {

struct MetricOptions {
    double pa_threshold = 0.01;  ///< tau_p: per-part Chamfer below this is a correct part
    double ca_threshold = 0.01;  ///< tau_c: squared contact-point distance below this is correct
    int match_points = 100;      ///< points per part in the matching cost (reference: 100)
    int points = 0;              ///< points per part used for the metrics; 0 = all in the record
};

/// Scores of one shape.
struct ShapeScore {
    double scd = 0.0;          ///< Chamfer between the assembled predicted and true shapes
    int parts_correct = 0;     ///< parts within pa_threshold
    int parts = 0;             ///< real parts
    int contacts_correct = 0;  ///< ordered contact pairs within ca_threshold
    /// Those within ca_threshold modulo each part's own symmetries (model/train/part_symmetry.h)
    int contacts_correct_sym = 0;
    int contacts = 0;  ///< ordered contact pairs in the ground truth
    /// Per true part (the record's order): the Chamfer between it under its matched prediction and
    /// under its true pose, the value PA compares with pa_threshold. Empty from inprocess_score.
    std::vector<float> part_chamfer;
    double part_accuracy() const { return parts ? double(parts_correct) / parts : 0.0; }
};

/// Scores predicted poses (one P x 7 PoseMatrix per record, rows in the record's part order)
/// against each record's ground truth. Throws Error(usage) when the counts or part numbers do
/// not match.
std::vector<ShapeScore> score_shapes(const std::vector<const io::ShapeRecord*>& truth,
                                     const std::vector<io::PoseMatrix>& predicted,
                                     const MetricOptions& options = {});

/// The in-process score of shape `r` (paper Eq. 12) from `copies[i]`, the score of the shape
/// with part i placed by the decoder and every other part at its true pose (r.part_count()
/// copies). Those other parts and their contacts are right by construction, so the parts and
/// contact pairs counted are the placed part's; SCD is the mean over the copies.
ShapeScore inprocess_score(const io::ShapeRecord& r, const std::vector<ShapeScore>& copies);

/// Sums over a set of shapes.
struct MetricTotals {
    std::size_t shapes = 0;
    long long parts = 0, parts_correct = 0, contacts = 0, contacts_correct = 0,
              contacts_correct_sym = 0;
    double scd_sum = 0.0, shape_pa_sum = 0.0;

    void add(const ShapeScore& s);
    void merge(const MetricTotals& other);
    double mean_scd() const { return shapes ? scd_sum / shapes : 0.0; }
    /// Reference PA: correct parts / all parts over the whole set.
    double pooled_pa() const { return parts ? double(parts_correct) / parts : 0.0; }
    /// Later work's PA: mean over shapes of each shape's part accuracy.
    double per_shape_pa() const { return shapes ? shape_pa_sum / shapes : 0.0; }
    /// Correct ordered contact pairs / all pairs (0 when there are none).
    double ca() const { return contacts ? double(contacts_correct) / contacts : 0.0; }
    /// The same, modulo each part's symmetries (>= ca()).
    double ca_sym() const { return contacts ? double(contacts_correct_sym) / contacts : 0.0; }
    /// {"shapes", "scd", "pa", "pa_per_shape", "ca", "ca_sym", "parts", "contacts"}
    nlohmann::json to_json() const;
};

}  // namespace partasm::model
