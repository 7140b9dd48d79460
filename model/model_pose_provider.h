// The trained network as the assembler's pose provider (pipeline/pose_provider.h): `partasm
// assemble --model` (docs/assembly.md).
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "model/assembly_model.h"
#include "pipeline/pose_provider.h"

namespace partasm::model {

class ModelPoseProvider : public pipeline::PoseProvider {
public:
    /// Loads the model (AssemblyModel::load: run folder or model.json). `name` goes to the
    /// report's "model" field (default: the path as given). Throws as AssemblyModel::load.
    explicit ModelPoseProvider(const std::string& path, std::string name = {}, std::string device = "cpu");

    std::string name() const override { return name_; }
    std::size_t max_parts() const override;
    int points() const override;
    /// True for models trained with the in-process decoder (stage "inprocess").
    bool supports_fixed() const override;

    /// Thread-safe (inference calls are serialised; libtorch parallelises inside each).
    /// Sample 0 is the zero-noise prediction when request.zero_noise_first; with fixed parts the
    /// decoder places the others around their kit poses (AssemblyModel::predict_inprocess).
    std::vector<io::PoseMatrix> predict(const pipeline::PreparedKit& kit, const pipeline::PoseRequest& request) override;

    const AssemblyModel& model() const { return *model_; }

private:
    std::shared_ptr<const AssemblyModel> model_;
    std::shared_ptr<std::mutex> mutex_ = std::make_shared<std::mutex>();  // one inference at a time
    std::string name_;
    std::string device_;
};

}  // namespace partasm::model
