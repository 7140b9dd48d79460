// The libtorch pose provider: loads an AssemblyModel on a device.
#include "model/train/model_pose_provider.h"

namespace partasm::model {

namespace {

PredictOptions on_device(std::string device) {
    PredictOptions o;
    o.device = std::move(device);
    return o;
}

}  // namespace

ModelPoseProvider::ModelPoseProvider(const std::string& path, std::string name, std::string device)
    : PredictorPoseProvider(std::make_shared<const AssemblyModel>(AssemblyModel::load(path)),
                            name.empty() ? path : std::move(name), on_device(std::move(device)),
                            true) {}

}  // namespace partasm::model
