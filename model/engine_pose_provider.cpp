#include "model/engine_pose_provider.h"

#include "model/kit_prediction.h"

namespace partasm::model {

EnginePoseProvider::EnginePoseProvider(const std::string& path, std::string name)
    : engine_(std::make_shared<const InferenceEngine>(InferenceEngine::load(path))),
      name_(name.empty() ? path : std::move(name)) {}

std::size_t EnginePoseProvider::max_parts() const { return std::size_t(engine_->config().max_parts); }

int EnginePoseProvider::points() const { return engine_->config().points; }

bool EnginePoseProvider::supports_fixed() const { return engine_->stage() == "inprocess"; }

std::vector<io::PoseMatrix> EnginePoseProvider::predict(const pipeline::PreparedKit& kit,
                                                        const pipeline::PoseRequest& request) {
    return predict_kit(*engine_, kit, request, PredictOptions{});
}

}  // namespace partasm::model
