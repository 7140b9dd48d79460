// The torch-free inference engine: the forward pass of every network of model/train/networks.cpp
// (the instance-encoded transformer, B-Global, the in-process decoder) on the CPU, from a model
// file (docs/model.md "Inference engine"). Small matrices in plain loops, the GEMMs through
// cblas_sgemm (OpenBLAS, one thread per call); shapes, noise samples and PointNet point chunks run
// in parallel on TBB (pipeline::set_thread_count). Its poses equal libtorch's within 1e-4
// (tests/model/engine/engine_test.cpp). Library partasm_model_engine: does not link libtorch.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/safetensors.h"
#include "io/shape_record.h"
#include "model/engine/model_config.h"
#include "model/engine/model_file.h"
#include "model/engine/prediction.h"
#include "model/engine/predictor.h"

namespace partasm::model {

struct EngineOptions {
    /// Points per PointNet chunk: every chunk runs through all PointNet layers and is max-pooled
    /// into its part's feature, so the per-point intermediates (chunk x 256 floats) stay in cache.
    int chunk_points = 256;
};

class InferenceEngine : public Predictor {
public:
    /// Loads a run folder or model.json (read_model_file's checks), then every tensor the
    /// architecture needs: Error(format) "<weights file>: tensor '<name>' is missing" / "has shape
    /// [..], the model needs [..]" / "holds NaN or infinity" / "unexpected tensor '<name>'".
    static InferenceEngine load(const std::string& path, const EngineOptions& options = {});
    /// The same from a file already read; keeps contents.tensors (the weights are used in place).
    static InferenceEngine from_contents(ModelFileContents contents,
                                         const EngineOptions& options = {});

    InferenceEngine(InferenceEngine&&) noexcept;
    InferenceEngine& operator=(InferenceEngine&&) noexcept;
    ~InferenceEngine();

    const ModelConfig& config() const override;
    const nlohmann::json& info() const override;
    bool has_inprocess_decoder() const override;

    /// Predictor::predict. options.batch_size is not used (shapes run in parallel);
    /// options.device must be "cpu" (Error(usage) otherwise). Thread-safe.
    std::vector<ShapePrediction> predict(const std::vector<const io::ShapeRecord*>& shapes,
                                         const PredictOptions& options = {}) const override;
    /// Predictor::predict_inprocess. Thread-safe.
    std::vector<std::vector<io::PoseMatrix>> predict_inprocess(
        const std::vector<const io::ShapeRecord*>& shapes,
        const std::vector<std::vector<bool>>& placed,
        const PredictOptions& options = {}) const override;

    struct Weights;

private:
    explicit InferenceEngine(std::shared_ptr<const Weights> weights);
    std::shared_ptr<const Weights> w_;
};

}  // namespace partasm::model
