// In-process assembly decoder, paper III-A ("Decoder") and IV-F.
#include "model/nn.h"

namespace partasm::model {

InprocessDecoderImpl::InprocessDecoderImpl(const ModelConfig& c) : config(c) {
    config.validate();
    input_proj = register_module("input_proj", torch::nn::Linear(c.d_model + c.noise_dim, c.d_model));
    for (int l = 0; l < c.decoder_layers; ++l) {
        layer_proj->push_back(torch::nn::Linear(c.d_model + 7 + c.encoding_dim(), c.d_model));
        layers->push_back(torch::nn::TransformerDecoderLayer(
            torch::nn::TransformerDecoderLayerOptions(c.d_model, c.heads).dim_feedforward(c.ff_dim).dropout(c.dropout)));
    }
    register_module("layer_proj", layer_proj);
    register_module("layers", layers);
    predictor = register_module("predictor", PosePredictor(c.d_model));
}

std::vector<torch::Tensor> InprocessDecoderImpl::forward(const torch::Tensor& query_features,
                                                         const torch::Tensor& query_mask,
                                                         const torch::Tensor& query_encoding,
                                                         const torch::Tensor& noise, const torch::Tensor& memory,
                                                         const torch::Tensor& memory_mask) {
    const auto B = query_features.size(0), Q = query_features.size(1);
    torch::Tensor h = query_features;
    if (config.noise_dim > 0) h = torch::cat({h, noise}, -1);
    h = input_proj(h);
    torch::Tensor pose = identity_poses({B, Q}, h.options());
    const torch::Tensor query_padding = query_mask.logical_not();
    const torch::Tensor memory_padding = memory_mask.logical_not();
    const torch::Tensor mem = memory.transpose(0, 1);
    std::vector<torch::Tensor> out;
    for (std::size_t l = 0; l < layers->size(); ++l) {
        std::vector<torch::Tensor> cat = {h, pose};
        if (config.encoding_dim() > 0) cat.push_back(query_encoding);
        torch::Tensor x = layer_proj[l]->as<torch::nn::Linear>()->forward(torch::cat(cat, -1));
        x = layers[l]->as<torch::nn::TransformerDecoderLayer>()->forward(x.transpose(0, 1), mem, {}, {},
                                                                         query_padding, memory_padding);
        h = x.transpose(0, 1);
        pose = predictor(h);
        out.push_back(pose);
    }
    return out;
}

}  // namespace partasm::model
