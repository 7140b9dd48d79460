#include "model/model_pose_provider.h"

#include "io/error.h"
#include "model/kit_prediction.h"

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
    o.device = device_;
    std::lock_guard<std::mutex> lock(*mutex_);
    return predict_kit(*model_, kit, request, o);
}

}  // namespace partasm::model
