// The assembly networks in libtorch: shared PointNet, instance encoding (paper Algorithm 1), the
// instance-encoded transformer (paper III-A), B-Global, the in-process decoder.
// Tensor conventions (REFERENCE.md):
//   B shapes, P part slots (padded; P <= max_parts), n points per part, S noise samples.
//   pose rows [tx, ty, tz, qw, qx, qy, qz]: canonical part frame -> normalized object space,
//   x = R(q) c + t.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <vector>

#include "model/engine/model_config.h"
#include "model/train/batch.h"

namespace partasm::model {

/// Shared PointNet (Qi et al. 2017) without batch norm: per-point MLP 3 -> 64 -> 128 -> 256 ->
/// out_dim with ReLU, max-pooled over the points. (... x n x 3) -> (... x out_dim).
struct PointNetImpl : torch::nn::Module {
    explicit PointNetImpl(int out_dim);
    torch::Tensor forward(const torch::Tensor& points);
    torch::nn::Linear l1{nullptr}, l2{nullptr}, l3{nullptr}, l4{nullptr};
};
TORCH_MODULE(PointNet);

/// Instance encoding, paper Algorithm 1: for each part the one-hot of its slot over max_parts
/// (inter-class) and/or the one-hot of its equivalence class over max_parts (intra-class).
/// slots, equivalence: B x P int64; padded slots (mask false) get zeros. B x P x encoding_dim.
torch::Tensor instance_encoding(const torch::Tensor& slots, const torch::Tensor& equivalence,
                                const torch::Tensor& mask, EncodingMode mode, int max_parts);

/// Pose predictor shared by every layer: Linear(in, 256) ReLU Linear(256, 256) ReLU
/// Linear(256, 7); translation through tanh, quaternion + [1,0,0,0] then normalized.
struct PosePredictorImpl : torch::nn::Module {
    explicit PosePredictorImpl(int in_dim);
    torch::Tensor forward(const torch::Tensor& features);  ///< ... x in_dim -> ... x 7
    torch::nn::Linear l1{nullptr}, l2{nullptr}, l3{nullptr};
};
TORCH_MODULE(PosePredictor);

/// Base of the assembly networks (transformer, B-Global): forward gives one (S * B) x P x 7 pose
/// tensor per refinement layer, the last one being the final prediction.
struct AssemblyNetImpl : torch::nn::Module {
    explicit AssemblyNetImpl(const ModelConfig& config) : config(config) {}
    virtual std::vector<torch::Tensor> forward(const NetInput& input) = 0;
    ModelConfig config;
};

/// The instance-encoded transformer (paper III-A). Layer l reads
/// Linear([h_{l-1}, pose_{l-1}, encoding]) (the instance encoding attached to the input of every
/// attention layer, the previous layer's pose fed to the next), runs a post-norm transformer
/// encoder layer with the padding mask, and predicts pose_l with the shared predictor.
/// h_0 = Linear([PointNet(points), noise]), pose_0 = identity.
struct AssemblyTransformerImpl : AssemblyNetImpl {
    explicit AssemblyTransformerImpl(const ModelConfig& config);
    std::vector<torch::Tensor> forward(const NetInput& input) override;
    /// Like forward, also returning the last layer's features (B x P x d_model) in `features`.
    std::vector<torch::Tensor> forward_features(const NetInput& input, torch::Tensor& features);

    PointNet pointnet{nullptr};
    torch::nn::Linear input_proj{nullptr};
    torch::nn::ModuleList layer_proj, layers;
    PosePredictor predictor{nullptr};
};

/// B-Global (paper Table I): each part's PointNet feature concatenated with the shape's global
/// feature (max over the shape's parts), the noise and the encoding, then an MLP and the pose
/// predictor. No attention; one "layer".
struct GlobalBaselineImpl : AssemblyNetImpl {
    explicit GlobalBaselineImpl(const ModelConfig& config);
    std::vector<torch::Tensor> forward(const NetInput& input) override;
    PointNet pointnet{nullptr};
    torch::nn::Linear hidden{nullptr};
    PosePredictor predictor{nullptr};
};

/// Builds the network that config.architecture names (weights initialised from the global
/// torch RNG: call torch::manual_seed first for reproducible weights).
std::shared_ptr<AssemblyNetImpl> make_network(const ModelConfig& config);

/// In-process assembly decoder (paper III-A "Decoder"): queries are the parts still to place,
/// memory the encoder's last-layer features over the parts already placed. Layer l reads
/// Linear([h_{l-1}, pose_{l-1}, encoding]) and runs a post-norm transformer decoder layer
/// (self-attention over the queries, cross-attention to the memory, both with padding masks).
struct InprocessDecoderImpl : torch::nn::Module {
    explicit InprocessDecoderImpl(const ModelConfig& config);
    /// query_features B x Q x d_model (PointNet features of the parts to place), query_mask B x Q,
    /// query_encoding B x Q x E, noise B x Q x noise_dim, memory B x M x d_model (encoder
    /// features of the placed parts), memory_poses B x M x 7 (their known poses, embedded and
    /// added to the memory), memory_mask B x M. Returns decoder_layers pose tensors B x Q x 7.
    std::vector<torch::Tensor> forward(const torch::Tensor& query_features,
                                       const torch::Tensor& query_mask,
                                       const torch::Tensor& query_encoding,
                                       const torch::Tensor& noise, const torch::Tensor& memory,
                                       const torch::Tensor& memory_poses,
                                       const torch::Tensor& memory_mask);
    ModelConfig config;
    torch::nn::Linear input_proj{nullptr}, memory_pose_proj{nullptr};
    torch::nn::ModuleList layer_proj, layers;
    PosePredictor predictor{nullptr};
};
TORCH_MODULE(InprocessDecoder);

}  // namespace partasm::model
