// B-Global (paper Table I, after Li et al. 2020 / Schor et al. 2019): no relation reasoning.
#include "model/nn.h"

namespace partasm::model {

GlobalBaselineImpl::GlobalBaselineImpl(const ModelConfig& c) : AssemblyNetImpl(c) {
    config.validate();
    pointnet = register_module("pointnet", PointNet(c.d_model));
    hidden = register_module("hidden", torch::nn::Linear(2 * c.d_model + c.noise_dim + c.encoding_dim(), c.d_model));
    predictor = register_module("predictor", PosePredictor(c.d_model));
}

std::vector<torch::Tensor> GlobalBaselineImpl::forward(const NetInput& in) {
    torch::Tensor f = pointnet(in.points);  // B x P x d
    // Global feature: max over the shape's real parts (padded slots pushed to -inf first).
    torch::Tensor masked = f.masked_fill(in.mask.logical_not().unsqueeze(-1), -1e30);
    torch::Tensor g = std::get<0>(masked.max(1, true)).expand_as(f);
    std::vector<torch::Tensor> cat = {f, g};
    if (config.noise_dim > 0) cat.push_back(in.noise);
    if (config.encoding_dim() > 0) cat.push_back(in.encoding);
    torch::Tensor h = torch::relu(hidden(torch::cat(cat, -1)));
    return {predictor(h)};
}

}  // namespace partasm::model
