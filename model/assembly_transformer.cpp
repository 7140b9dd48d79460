// The instance-encoded transformer, paper III-A ("Encoder", "Predictor").
#include "model/nn.h"

namespace partasm::model {

AssemblyTransformerImpl::AssemblyTransformerImpl(const ModelConfig& c) : AssemblyNetImpl(c) {
    config.validate();
    pointnet = register_module("pointnet", PointNet(c.d_model));
    input_proj = register_module("input_proj", torch::nn::Linear(c.d_model + c.noise_dim, c.d_model));
    for (int l = 0; l < c.layers; ++l) {
        // Positional encoding is omitted (paper III-A): the instance encoding, attached to the
        // input of every attention layer, is what tells parts apart.
        layer_proj->push_back(torch::nn::Linear(c.d_model + 7 + c.encoding_dim(), c.d_model));
        layers->push_back(torch::nn::TransformerEncoderLayer(
            torch::nn::TransformerEncoderLayerOptions(c.d_model, c.heads).dim_feedforward(c.ff_dim).dropout(c.dropout)));
    }
    register_module("layer_proj", layer_proj);
    register_module("layers", layers);
    predictor = register_module("predictor", PosePredictor(c.d_model));
}

std::vector<torch::Tensor> AssemblyTransformerImpl::forward(const NetInput& input) {
    torch::Tensor features;
    return forward_features(input, features);
}

std::vector<torch::Tensor> AssemblyTransformerImpl::forward_features(const NetInput& in, torch::Tensor& features) {
    const auto B = in.points.size(0), P = in.points.size(1);
    torch::Tensor h = pointnet(in.points);  // B x P x d
    if (config.noise_dim > 0) h = torch::cat({h, in.noise}, -1);
    h = input_proj(h);
    torch::Tensor pose = identity_poses({B, P}, h.options());
    const torch::Tensor padding = in.mask.logical_not();  // B x P, true = ignore
    std::vector<torch::Tensor> out;
    out.reserve(layers->size());
    for (std::size_t l = 0; l < layers->size(); ++l) {
        std::vector<torch::Tensor> cat = {h, pose};
        if (config.encoding_dim() > 0) cat.push_back(in.encoding);
        torch::Tensor x = layer_proj[l]->as<torch::nn::Linear>()->forward(torch::cat(cat, -1));
        // libtorch's attention is sequence-first: P x B x d.
        x = layers[l]->as<torch::nn::TransformerEncoderLayer>()->forward(x.transpose(0, 1), {}, padding);
        h = x.transpose(0, 1);
        // Each layer's pose is fed to the next (coarse-to-fine refinement, DGL-Net style).
        pose = predictor(h);
        out.push_back(pose);
    }
    features = h;
    return out;
}

std::shared_ptr<AssemblyNetImpl> make_network(const ModelConfig& config) {
    config.validate();
    if (config.architecture == Architecture::global) return std::make_shared<GlobalBaselineImpl>(config);
    return std::make_shared<AssemblyTransformerImpl>(config);
}

}  // namespace partasm::model
