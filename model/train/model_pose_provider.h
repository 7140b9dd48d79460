// The trained network as the assembler's pose provider, run on libtorch (any device):
// `partasm-torch assemble --model` (docs/assembly.md). EnginePoseProvider
// (model/engine/engine_pose_provider.h) is the same without libtorch.
#pragma once

#include <string>

#include "model/engine/predictor_pose_provider.h"
#include "model/train/assembly_model.h"

namespace partasm::model {

class ModelPoseProvider : public PredictorPoseProvider {
public:
    /// Loads the model (AssemblyModel::load: run folder or model.json). `name` goes to the
    /// report's "model" field (default: the path as given). Throws as AssemblyModel::load.
    /// Inference calls are serialised; libtorch parallelises inside each.
    explicit ModelPoseProvider(const std::string& path, std::string name = {},
                               std::string device = "auto");

    const AssemblyModel& model() const { return static_cast<const AssemblyModel&>(predictor()); }
};

}  // namespace partasm::model
