// The trained network as the assembler's pose provider (pipeline/pose_provider.h), run by the
// torch-free inference engine (model/engine.h): what `partasm assemble` uses (docs/assembly.md).
// ModelPoseProvider (model/model_pose_provider.h) is the same on libtorch (partasm-torch).
#pragma once

#include <memory>
#include <string>

#include "model/engine.h"
#include "pipeline/pose_provider.h"

namespace partasm::model {

class EnginePoseProvider : public pipeline::PoseProvider {
public:
    /// Loads the model (InferenceEngine::load: run folder or model.json). `name` goes to the
    /// report's "model" field (default: the path as given). Throws as InferenceEngine::load.
    explicit EnginePoseProvider(const std::string& path, std::string name = {});

    std::string name() const override { return name_; }
    std::size_t max_parts() const override;
    int points() const override;
    /// True for models trained with the in-process decoder (stage "inprocess").
    bool supports_fixed() const override;

    /// Thread-safe. Sample 0 is the zero-noise prediction when request.zero_noise_first; with
    /// fixed parts the decoder places the others around their kit poses.
    std::vector<io::PoseMatrix> predict(const pipeline::PreparedKit& kit, const pipeline::PoseRequest& request) override;

    const InferenceEngine& engine() const { return *engine_; }

private:
    std::shared_ptr<const InferenceEngine> engine_;
    std::string name_;
};

}  // namespace partasm::model
