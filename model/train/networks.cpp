// The networks (paper III-A): shared PointNet, instance encoding (Algorithm 1), pose predictor,
// the instance-encoded transformer, the B-Global baseline and the in-process decoder.
// One translation unit: libtorch headers make each one slow to compile.
#include "model/train/batch.h"
#include "model/train/networks.h"
#include "model/train/pose_ops.h"

namespace partasm::model {

// ---- pointnet.cpp ----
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
    // REFERENCE.md: translation through tanh; quaternion biased by [1, 0, 0, 0] then normalized,
    // so an untrained predictor starts near the identity rotation.
    torch::Tensor t = torch::tanh(x.narrow(-1, 0, 3));
    torch::Tensor bias = torch::zeros({4}, x.options());
    bias[0] = 1.0;
    torch::Tensor q = x.narrow(-1, 3, 4) + bias;
    q = q / q.norm(2, -1, true).clamp_min(1e-8);
    return torch::cat({t, q}, -1);
}

// ---- instance_encoding.cpp ----
// Instance encoding, paper III-A and Algorithm 1.

torch::Tensor instance_encoding(const torch::Tensor& slots, const torch::Tensor& equivalence,
                                const torch::Tensor& mask, EncodingMode mode, int max_parts) {
    const auto options = torch::TensorOptions().dtype(torch::kFloat32).device(slots.device());
    std::vector<torch::Tensor> parts;
    // Algorithm 1: v_inter = one_hot(i) over the N_max slots, v_intra = one_hot(k) of the part's
    // equivalence class C_k; v = (v_inter, v_intra).
    if (mode == EncodingMode::inter || mode == EncodingMode::both)
        parts.push_back(torch::one_hot(slots.clamp(0, max_parts - 1), max_parts).to(options));
    if (mode == EncodingMode::intra || mode == EncodingMode::both)
        parts.push_back(torch::one_hot(equivalence.clamp(0, max_parts - 1), max_parts).to(options));
    if (parts.empty()) return torch::zeros({slots.size(0), slots.size(1), 0}, options);
    torch::Tensor v = parts.size() == 1 ? parts[0] : torch::cat(parts, -1);
    return v * mask.unsqueeze(-1).to(options);
}

// ---- assembly_transformer.cpp ----
// The instance-encoded transformer, paper III-A ("Encoder", "Predictor").

namespace {

/// Appends `count` refinement layers of type Layer (a transformer encoder or decoder layer):
/// each an input projection of (features, previous pose, instance encoding) to d_model in
/// `layer_proj`, and the attention layer in `layers`. Constructed in that order, layer by layer,
/// so that the seeded initial weights follow the same sequence.
template <class Layer, class LayerOptions>
void add_refinement_layers(const ModelConfig& c, int count, torch::nn::ModuleList& layer_proj,
                           torch::nn::ModuleList& layers) {
    for (int l = 0; l < count; ++l) {
        layer_proj->push_back(torch::nn::Linear(c.d_model + 7 + c.encoding_dim(), c.d_model));
        layers->push_back(
            Layer(LayerOptions(c.d_model, c.heads).dim_feedforward(c.ff_dim).dropout(c.dropout)));
    }
}

}  // namespace

AssemblyTransformerImpl::AssemblyTransformerImpl(const ModelConfig& c) : AssemblyNetImpl(c) {
    config.validate();
    pointnet = register_module("pointnet", PointNet(c.d_model));
    input_proj =
        register_module("input_proj", torch::nn::Linear(c.d_model + c.noise_dim, c.d_model));
    // Positional encoding is omitted (paper III-A): the instance encoding, attached to the
    // input of every attention layer, is what tells parts apart.
    add_refinement_layers<torch::nn::TransformerEncoderLayer,
                          torch::nn::TransformerEncoderLayerOptions>(c, c.layers, layer_proj,
                                                                     layers);
    register_module("layer_proj", layer_proj);
    register_module("layers", layers);
    predictor = register_module("predictor", PosePredictor(c.d_model));
}

std::vector<torch::Tensor> AssemblyTransformerImpl::forward(const NetInput& input) {
    torch::Tensor features;
    return forward_features(input, features);
}

std::vector<torch::Tensor> AssemblyTransformerImpl::forward_features(const NetInput& in,
                                                                     torch::Tensor& features) {
    const auto S = in.samples, B = in.points.size(0), P = in.points.size(1);
    // PointNet once per shape, then one copy per noise sample.
    torch::Tensor h = repeat_samples(pointnet(in.points), S);  // (S B) x P x d
    if (config.noise_dim > 0) h = torch::cat({h, in.noise}, -1);
    h = input_proj(h);
    torch::Tensor pose = identity_poses({S * B, P}, h.options());
    const torch::Tensor padding = repeat_samples(in.mask.logical_not(), S);  // true = ignore
    const torch::Tensor encoding = repeat_samples(in.encoding, S);
    std::vector<torch::Tensor> out;
    out.reserve(layers->size());
    for (std::size_t l = 0; l < layers->size(); ++l) {
        std::vector<torch::Tensor> cat = {h, pose};
        if (config.encoding_dim() > 0) cat.push_back(encoding);
        torch::Tensor x = layer_proj[l]->as<torch::nn::Linear>()->forward(torch::cat(cat, -1));
        // libtorch's attention is sequence-first: P x B x d.
        x = layers[l]->as<torch::nn::TransformerEncoderLayer>()->forward(x.transpose(0, 1), {},
                                                                         padding);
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
    if (config.architecture == Architecture::global)
        return std::make_shared<GlobalBaselineImpl>(config);
    return std::make_shared<AssemblyTransformerImpl>(config);
}

// ---- global_baseline.cpp ----
// B-Global (paper Table I, after Li et al. 2020 / Schor et al. 2019): no relation reasoning.

GlobalBaselineImpl::GlobalBaselineImpl(const ModelConfig& c) : AssemblyNetImpl(c) {
    config.validate();
    pointnet = register_module("pointnet", PointNet(c.d_model));
    hidden = register_module(
        "hidden", torch::nn::Linear(2 * c.d_model + c.noise_dim + c.encoding_dim(), c.d_model));
    predictor = register_module("predictor", PosePredictor(c.d_model));
}

std::vector<torch::Tensor> GlobalBaselineImpl::forward(const NetInput& in) {
    const auto S = in.samples;
    torch::Tensor f = pointnet(in.points);  // B x P x d
    // Global feature: max over the shape's real parts (padded slots pushed to -inf first).
    torch::Tensor masked = f.masked_fill(in.mask.logical_not().unsqueeze(-1), -1e30);
    torch::Tensor g = std::get<0>(masked.max(1, true)).expand_as(f);
    std::vector<torch::Tensor> cat = {repeat_samples(f, S), repeat_samples(g, S)};
    if (config.noise_dim > 0) cat.push_back(in.noise);
    if (config.encoding_dim() > 0) cat.push_back(repeat_samples(in.encoding, S));
    torch::Tensor h = torch::relu(hidden(torch::cat(cat, -1)));
    return {predictor(h)};
}

// ---- inprocess_decoder.cpp ----
// In-process assembly decoder, paper III-A ("Decoder") and IV-F.

InprocessDecoderImpl::InprocessDecoderImpl(const ModelConfig& c) : config(c) {
    config.validate();
    input_proj =
        register_module("input_proj", torch::nn::Linear(c.d_model + c.noise_dim, c.d_model));
    memory_pose_proj = register_module("memory_pose_proj", torch::nn::Linear(7, c.d_model));
    add_refinement_layers<torch::nn::TransformerDecoderLayer,
                          torch::nn::TransformerDecoderLayerOptions>(c, c.decoder_layers,
                                                                     layer_proj, layers);
    register_module("layer_proj", layer_proj);
    register_module("layers", layers);
    predictor = register_module("predictor", PosePredictor(c.d_model));
}

std::vector<torch::Tensor> InprocessDecoderImpl::forward(
    const torch::Tensor& query_features, const torch::Tensor& query_mask,
    const torch::Tensor& query_encoding, const torch::Tensor& noise, const torch::Tensor& memory,
    const torch::Tensor& memory_poses, const torch::Tensor& memory_mask) {
    const auto B = query_features.size(0), Q = query_features.size(1);
    torch::Tensor h = query_features;
    if (config.noise_dim > 0) h = torch::cat({h, noise}, -1);
    h = input_proj(h);
    torch::Tensor pose = identity_poses({B, Q}, h.options());
    const torch::Tensor query_padding = query_mask.logical_not();
    const torch::Tensor memory_padding = memory_mask.logical_not();
    // The placed parts' poses are known: embedded and added to their encoder features.
    const torch::Tensor mem = (memory + memory_pose_proj(memory_poses)).transpose(0, 1);
    std::vector<torch::Tensor> out;
    for (std::size_t l = 0; l < layers->size(); ++l) {
        std::vector<torch::Tensor> cat = {h, pose};
        if (config.encoding_dim() > 0) cat.push_back(query_encoding);
        torch::Tensor x = layer_proj[l]->as<torch::nn::Linear>()->forward(torch::cat(cat, -1));
        x = layers[l]->as<torch::nn::TransformerDecoderLayer>()->forward(
            x.transpose(0, 1), mem, {}, {}, query_padding, memory_padding);
        h = x.transpose(0, 1);
        pose = predictor(h);
        out.push_back(pose);
    }
    return out;
}

}  // namespace partasm::model
