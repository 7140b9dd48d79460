#include "model/model_pose_provider.h"

#include "io/error.h"

namespace partasm::model {

ModelPoseProvider::ModelPoseProvider(const std::string& path, std::string name, std::string device)
    : model_(std::make_shared<const AssemblyModel>(AssemblyModel::load(path))),
      name_(name.empty() ? path : std::move(name)),
      device_(std::move(device)) {}

std::size_t ModelPoseProvider::max_parts() const { return std::size_t(model_->config().max_parts); }

int ModelPoseProvider::points() const { return model_->config().points; }

bool ModelPoseProvider::supports_fixed() const { return model_->stage() == "inprocess"; }

std::vector<io::PoseMatrix> ModelPoseProvider::predict(const pipeline::PreparedKit& kit,
                                                       const pipeline::PoseRequest& request) {
    PredictOptions o;
    o.samples = request.samples;
    o.seed = request.seed;
    o.zero_noise_first = request.zero_noise_first;
    o.batch_size = 1;
    o.device = device_;
    const std::vector<const io::ShapeRecord*> shapes{&kit.record};
    std::lock_guard<std::mutex> lock(*mutex_);
    if (!request.fixed.empty()) {
        std::vector<bool> placed(kit.part_count(), false);
        for (int i : request.fixed) placed.at(std::size_t(i)) = true;
        return model_->predict_inprocess(shapes, {placed}, o).at(0);
    }
    const std::vector<ShapePrediction> p = model_->predict(shapes, o);
    std::vector<io::PoseMatrix> out;
    for (std::size_t s = 0; s < p.at(0).poses.size(); ++s) out.push_back(p[0].final_poses(s));
    return out;
}

}  // namespace partasm::model
