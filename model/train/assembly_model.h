// A trained assembly model loaded from its model files (model.json + model.safetensors,
// docs/model.md), and inference on shapes: the public face of model/ for `partasm eval` and
// `partasm assemble`. No torch types in this header.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/shape_record.h"
#include "model/engine/model_config.h"
#include "model/engine/prediction.h"
#include "model/engine/predictor.h"

namespace partasm::model {

class AssemblyModel : public Predictor {
public:
    /// Loads a run folder (model.json inside) or a model.json path. Checks the format tag and
    /// version, the architecture, the weights' SHA-256 and every tensor's name, shape and
    /// finiteness. Throws Error(input) for a missing/unreadable file, Error(format) for anything
    /// that does not fit (never crashes on a corrupt file).
    static AssemblyModel load(const std::string& path);

    AssemblyModel(AssemblyModel&&) noexcept;
    AssemblyModel& operator=(AssemblyModel&&) noexcept;
    ~AssemblyModel();

    const ModelConfig& config() const override;
    const nlohmann::json& info() const override;
    bool has_inprocess_decoder() const override;

    /// Predictor::predict, on options.device ("cpu", "cuda" or "auto"), options.batch_size shapes
    /// per forward pass.
    std::vector<ShapePrediction> predict(const std::vector<const io::ShapeRecord*>& shapes,
                                         const PredictOptions& options = {}) const override;
    /// Predictor::predict_inprocess.
    std::vector<std::vector<io::PoseMatrix>> predict_inprocess(
        const std::vector<const io::ShapeRecord*>& shapes,
        const std::vector<std::vector<bool>>& placed,
        const PredictOptions& options = {}) const override;

    struct Impl;

private:
    explicit AssemblyModel(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace partasm::model
