#include "model/engine_pose_provider.h"

namespace partasm::model {

EnginePoseProvider::EnginePoseProvider(const std::string& path, std::string name)
    : engine_(std::make_shared<const InferenceEngine>(InferenceEngine::load(path))),
      name_(name.empty() ? path : std::move(name)) {}

std::size_t EnginePoseProvider::max_parts() const { return std::size_t(engine_->config().max_parts); }

int EnginePoseProvider::points() const { return engine_->config().points; }

bool EnginePoseProvider::supports_fixed() const { return engine_->stage() == "inprocess"; }

std::vector<io::PoseMatrix> EnginePoseProvider::predict(const pipeline::PreparedKit& kit,
                                                        const pipeline::PoseRequest& request) {
    PredictOptions o;
    o.samples = request.samples;
    o.seed = request.seed;
    o.zero_noise_first = request.zero_noise_first;
    o.batch_size = 1;
    const std::vector<const io::ShapeRecord*> shapes{&kit.record};
    if (!request.fixed.empty()) {
        std::vector<bool> placed(kit.part_count(), false);
        for (int i : request.fixed) placed.at(std::size_t(i)) = true;
        return engine_->predict_inprocess(shapes, {placed}, o).at(0);
    }
    const std::vector<ShapePrediction> p = engine_->predict(shapes, o);
    std::vector<io::PoseMatrix> out;
    for (std::size_t s = 0; s < p.at(0).poses.size(); ++s) out.push_back(p[0].final_poses(s));
    return out;
}

}  // namespace partasm::model
