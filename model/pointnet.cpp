#include "model/nn.h"

namespace partasm::model {

PointNetImpl::PointNetImpl(int out_dim) {
    l1 = register_module("l1", torch::nn::Linear(3, 64));
    l2 = register_module("l2", torch::nn::Linear(64, 128));
    l3 = register_module("l3", torch::nn::Linear(128, 256));
    l4 = register_module("l4", torch::nn::Linear(256, out_dim));
}

torch::Tensor PointNetImpl::forward(const torch::Tensor& points) {
    torch::Tensor x = torch::relu(l1(points));
    x = torch::relu(l2(x));
    x = torch::relu(l3(x));
    x = l4(x);
    // Symmetric max-pool over the points: the feature is invariant to point order.
    return std::get<0>(x.max(-2));
}

PosePredictorImpl::PosePredictorImpl(int in_dim) {
    l1 = register_module("l1", torch::nn::Linear(in_dim, 256));
    l2 = register_module("l2", torch::nn::Linear(256, 256));
    l3 = register_module("l3", torch::nn::Linear(256, 7));
}

torch::Tensor PosePredictorImpl::forward(const torch::Tensor& features) {
    torch::Tensor x = torch::relu(l1(features));
    x = torch::relu(l2(x));
    x = l3(x);
    // REFERENCE.md: translation through tanh; quaternion biased by [1, 0, 0, 0] then normalised,
    // so an untrained predictor starts near the identity rotation.
    torch::Tensor t = torch::tanh(x.narrow(-1, 0, 3));
    torch::Tensor bias = torch::zeros({4}, x.options());
    bias[0] = 1.0;
    torch::Tensor q = x.narrow(-1, 3, 4) + bias;
    q = q / q.norm(2, -1, true).clamp_min(1e-8);
    return torch::cat({t, q}, -1);
}

}  // namespace partasm::model
