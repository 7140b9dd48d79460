// Template retrieval as a Predictor (model/engine/predictor.h): a kit is assembled with the
// poses of the most similar shape of a template library (model/engine/template_library.h,
// docs/model.md "Template retrieval"); the K cheapest templates are the K candidates of a
// Min-of-K, one that would place every part as an earlier one passed over
// (RetrievalOptions::distinct_samples); in-process assembly moves the best-fitting template onto
// the placed parts.
// Torch-free, so `partasm` and `partasm-torch` run it alike.
#pragma once

#include <cstddef>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/shape_record.h"
#include "model/engine/model_config.h"
#include "model/engine/predictor.h"
#include "model/engine/template_library.h"

namespace partasm::model {

/// Templates predict_inprocess compares with the placed parts (the cheapest by descriptor). 100
/// since the match cost counts in their rank (RetrievalOptions::inprocess_cost_weight): chosen on
/// the val splits (docs/model.md "The match cost in-process"); 30 before.
inline constexpr std::size_t kInprocessRerank = 100;
/// In-process assembly pairs a template's parts with the kit's again, a placed part paying this
/// per unit of distance (normalized units) between where it is and where the aligned template
/// puts the part it is paired with; then aligns again. Chosen on the val splits with the parts in
/// a random order (docs/model.md "Template retrieval").
inline constexpr double kPlacedPositionWeight = 3.0;
/// At most this many rounds of pairing again and aligning again per template.
inline constexpr int kInprocessRepairRounds = 2;
/// After the rigid fit, the parts to place follow the placed parts' spacing: along each axis of
/// the moved template, where the placed parts' positions spread at least this much (root mean
/// square about their mean, normalized units), the least-squares scale from the template's
/// placed positions to the true ones (clamped to [1/3, 3]) is applied to the other parts'
/// positions about the placed parts' mean. Chosen on the val splits (docs/model.md "In-process
/// assembly").
inline constexpr double kPlacedScaleMinSpread = 0.05;

/// In-process assembly looks this far down its ranking for a template that leaves no part to
/// place floating (RetrievalOptions::inprocess_float_gap): the 5 best-ranked templates. Chosen
/// on the val splits (docs/model.md "Floating parts": 3, 5 and 10 within 2 parts of each other).
inline constexpr std::size_t kInprocessFloatWindow = 5;

/// A template library as a Predictor (model/engine/predictor.h): sample k of a shape is the k-th
/// cheapest template's poses (one layer; of the kDistinctPool x K cheapest, those that would
/// place every part as an earlier sample does go behind: RetrievalOptions::distinct_samples;
/// without a category, other categories' nearest come in: cover_categories_from), so
/// eval's Min-of-K and assemble's --samples work as for a network. In-process assembly without a
/// decoder: each of the kInprocessRerank cheapest templates, its layout stretched to the kit's part
/// sizes (TemplateLibrary::stretched_poses), is moved rigidly onto the placed parts (Umeyama on
/// their clouds), its parts paired with the kit's again with the placed parts' positions in the
/// cost and moved again, and the one the placed parts fit best
/// (RetrievalOptions::inprocess_cost_weight adds its match cost,
/// RetrievalOptions::inprocess_neighbour_weight how far it misplaces the placed parts that the
/// parts to place stand against) lends
/// the other parts its moved poses, spaced as the placed parts are (kPlacedScaleMinSpread), a part
/// whose twin is placed then taking the twin's free mirror slot (RetrievalOptions::mirror); of
/// the kInprocessFloatWindow best, those that leave a part floating go behind the others
/// (RetrievalOptions::inprocess_float_gap). has_inprocess_decoder() is true: predict_inprocess
/// works.
class RetrievalPredictor : public Predictor {
public:
    explicit RetrievalPredictor(TemplateLibrary library, nlohmann::json info = {});
    static std::shared_ptr<RetrievalPredictor> load(const std::string& path);

    const ModelConfig& config() const override { return config_; }
    const nlohmann::json& info() const override { return info_; }
    bool has_inprocess_decoder() const override { return true; }
    std::vector<ShapePrediction> predict(const std::vector<const io::ShapeRecord*>& shapes,
                                         const PredictOptions& options = {}) const override;
    /// The placed parts keep their record poses; the others take the best-fitting template's
    /// poses moved onto them (sample k: the k-th best fit). Throws Error(usage) as
    /// check_placed_masks.
    std::vector<std::vector<io::PoseMatrix>> predict_inprocess(
        const std::vector<const io::ShapeRecord*>& shapes,
        const std::vector<std::vector<bool>>& placed,
        const PredictOptions& options = {}) const override;

    const TemplateLibrary& library() const { return library_; }
    /// Throws Error(usage) "category 'X': the template library holds none (it has ...)" unless
    /// `category` is empty or a category of the library (PredictOptions::category).
    void check_category(const std::string& category) const;

private:
    TemplateLibrary library_;
    nlohmann::json info_;
    ModelConfig config_;
};

}  // namespace partasm::model
