// The engine's pose provider: loads an InferenceEngine.
#include "model/engine/engine_pose_provider.h"

namespace partasm::model {

// The engine is thread-safe and runs one kit per call on its own threads: no serialising.
EnginePoseProvider::EnginePoseProvider(const std::string& path, std::string name)
    : PredictorPoseProvider(std::make_shared<const InferenceEngine>(InferenceEngine::load(path)),
                            name.empty() ? path : std::move(name), PredictOptions{}, false) {}

}  // namespace partasm::model
