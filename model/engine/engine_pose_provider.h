// The trained network as the assembler's pose provider, run by the torch-free inference engine
// (model/engine/engine.h): what `partasm assemble` uses (docs/assembly.md). ModelPoseProvider
// (model/train/model_pose_provider.h) is the same on libtorch (partasm-torch).
#pragma once

#include <string>

#include "model/engine/engine.h"
#include "model/engine/predictor_pose_provider.h"

namespace partasm::model {

class EnginePoseProvider : public PredictorPoseProvider {
public:
    /// Loads the model (InferenceEngine::load: run folder or model.json). `name` goes to the
    /// report's "model" field (default: the path as given). Throws as InferenceEngine::load.
    explicit EnginePoseProvider(const std::string& path, std::string name = {});

    const InferenceEngine& engine() const {
        return static_cast<const InferenceEngine&>(predictor());
    }
};

}  // namespace partasm::model
