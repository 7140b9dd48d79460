// What a trained network offers for inference, whichever implementation runs it: the torch-free
// InferenceEngine (model/engine/engine.h) or the libtorch AssemblyModel
// (model/train/assembly_model.h). Declared once here so the two cannot drift apart.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/shape_record.h"
#include "model/engine/model_config.h"
#include "model/engine/prediction.h"

namespace partasm::model {

class Predictor {
public:
    virtual ~Predictor() = default;

    virtual const ModelConfig& config() const = 0;
    /// The whole model.json (architecture, conventions, dataset hash, training metrics).
    virtual const nlohmann::json& info() const = 0;
    /// True when the model file holds an in-process decoder (trained with stage "inprocess"):
    /// only then does predict_inprocess work.
    virtual bool has_inprocess_decoder() const = 0;
    /// "inprocess" or "assembly", as written in reports and model.json.
    std::string stage() const { return has_inprocess_decoder() ? "inprocess" : "assembly"; }

    /// Predicts poses for each shape from its canonical part clouds (the first config().points
    /// points of each part), equivalence ids and part order. Ground-truth poses are not read.
    /// poses[sample][layer] per shape, noise from shape_noise(seed, position, ...), so both
    /// implementations draw the same noise. Throws Error(format) for a shape with more than
    /// max_parts parts or too few points, Error(usage) for a device the implementation lacks.
    virtual std::vector<ShapePrediction> predict(const std::vector<const io::ShapeRecord*>& shapes,
                                                 const PredictOptions& options = {}) const = 0;

    /// In-process assembly (paper III-A): the parts with placed[i] true keep their record poses
    /// (known); the others are posed by the decoder. Needs has_inprocess_decoder(). Returns, per
    /// shape and sample, P x 7 poses (placed rows copied from the record). Throws Error(usage)
    /// (check_placed_masks).
    virtual std::vector<std::vector<io::PoseMatrix>> predict_inprocess(
        const std::vector<const io::ShapeRecord*>& shapes,
        const std::vector<std::vector<bool>>& placed, const PredictOptions& options = {}) const = 0;

protected:
    Predictor() = default;
    Predictor(const Predictor&) = default;
    Predictor(Predictor&&) = default;
    Predictor& operator=(const Predictor&) = default;
    Predictor& operator=(Predictor&&) = default;
};

}  // namespace partasm::model
