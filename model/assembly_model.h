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
#include "model/model_config.h"
#include "model/prediction.h"

namespace partasm::model {

class AssemblyModel {
public:
    /// Loads a run folder (model.json inside) or a model.json path. Checks the format tag and
    /// version, the architecture, the weights' SHA-256 and every tensor's name, shape and
    /// finiteness. Throws Error(input) for a missing/unreadable file, Error(model) for anything
    /// that does not fit (never crashes on a corrupt file).
    static AssemblyModel load(const std::string& path);

    AssemblyModel(AssemblyModel&&) noexcept;
    AssemblyModel& operator=(AssemblyModel&&) noexcept;
    ~AssemblyModel();

    const ModelConfig& config() const;
    /// The whole model.json (architecture, conventions, dataset hash, training metrics).
    const nlohmann::json& info() const;
    /// "assembly" or "inprocess" (a decoder for in-process assembly is included).
    std::string stage() const;

    /// Predicts poses for each shape from its canonical part clouds (the first config().points
    /// points of each part), equivalence ids and part order. Ground-truth poses are not read.
    /// Throws Error(format) for a shape with more than max_parts parts or too few points.
    std::vector<ShapePrediction> predict(const std::vector<const io::ShapeRecord*>& shapes,
                                         const PredictOptions& options = {}) const;

    /// In-process assembly (paper III-A): the parts with placed[i] true keep their record poses
    /// (known); the others are posed by the decoder. Needs stage() == "inprocess". Returns, per
    /// shape and sample, P x 7 poses (placed rows copied from the record). Throws Error(usage).
    std::vector<std::vector<io::PoseMatrix>> predict_inprocess(const std::vector<const io::ShapeRecord*>& shapes,
                                                               const std::vector<std::vector<bool>>& placed,
                                                               const PredictOptions& options = {}) const;

    struct Impl;

private:
    explicit AssemblyModel(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace partasm::model
