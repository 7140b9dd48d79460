// INTERNAL header of partasm_model: the networks, losses and batch tensors, in libtorch types.
// It is the one model/ header that includes <torch/torch.h>; the public headers (train.h,
// model_config.h, matching.h, model_file.h) do not. Used by model/*.cpp, tests/model and bench/.
//
// Tensor conventions (REFERENCE.md):
//   B shapes, P part slots (padded; P <= max_parts), n points per part, S noise samples.
//   pose rows [tx, ty, tz, qw, qx, qy, qz]: canonical part frame -> normalised object space,
//   x = R(q) c + t.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <memory>
#include <vector>

#include "io/safetensors.h"
#include "io/shape_record.h"
#include "model/model_config.h"

namespace partasm::model {

// ---- batch -------------------------------------------------------------------------------------

/// A batch of shapes as dense padded tensors (padded slots are zero, mask false).
struct Batch {
    torch::Tensor points;       ///< B x P x n x 3 float, part canonical frame
    torch::Tensor poses;        ///< B x P x 7 float, ground truth (identity in padded slots)
    torch::Tensor equivalence;  ///< B x P int64 equivalence class (0-based), -1 padded
    torch::Tensor slots;        ///< B x P int64 inter-class slot of each part (its input index)
    torch::Tensor mask;         ///< B x P bool, true for real parts
    torch::Tensor contacts;     ///< B x P x P x 4 float [flag, x, y, z] (ShapeRecord::contacts)

    std::int64_t size() const { return points.size(0); }
    std::int64_t slot_count() const { return points.size(1); }
    Batch to(const torch::Device& device) const;
    /// Rows [begin, end) of every tensor.
    Batch slice(std::int64_t begin, std::int64_t end) const;
    /// Each shape repeated `times` times, sample-major: row s * B + b is shape b.
    Batch repeat(std::int64_t times) const;
};

/// Packs records into a batch with P = the largest part count among them, keeping the first
/// `points` points of every part (the dataset stores them in sampling order, so a prefix is a
/// uniform subset). Throws Error(format) "<shape id>: ..." when a record has fewer points or more
/// than `max_parts` parts.
Batch make_batch(const std::vector<const io::ShapeRecord*>& records, int points, int max_parts);

// ---- geometry ----------------------------------------------------------------------------------

/// Rotates points (... x n x 3) by unit quaternions (... x 4, [w, x, y, z]).
torch::Tensor quaternion_rotate(const torch::Tensor& q, const torch::Tensor& points);
/// Applies poses (... x 7) to points (... x n x 3): R(q) p + t.
torch::Tensor transform_points(const torch::Tensor& poses, const torch::Tensor& points);
/// The identity pose [0,0,0,1,0,0,0] broadcast to sizes... x 7.
torch::Tensor identity_poses(torch::IntArrayRef leading, const torch::TensorOptions& options);

/// For each point of a (M x n x 3) the index of its nearest valid point of b (M x m x 3), by
/// squared distance, computed without gradient in chunks; b_valid (M x m bool) may be undefined
/// (all valid). M x n int64.
torch::Tensor nearest_indices(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& b_valid);

/// Squared-distance Chamfer (REFERENCE.md: mean_a min_b |a-b|^2 + mean_b min_a |a-b|^2) per row
/// M, over the valid points only (a_valid M x n, b_valid M x m bool; undefined = all valid).
/// Nearest neighbours come from nearest_indices (no gradient); the gathered squared distances
/// carry the gradient, so backward costs O(n) instead of cdist's O(n m). M float.
torch::Tensor chamfer_distance(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& a_valid = {},
                               const torch::Tensor& b_valid = {});

// ---- network -----------------------------------------------------------------------------------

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
/// Linear(256, 7); translation through tanh, quaternion + [1,0,0,0] then normalised.
struct PosePredictorImpl : torch::nn::Module {
    explicit PosePredictorImpl(int in_dim);
    torch::Tensor forward(const torch::Tensor& features);  ///< ... x in_dim -> ... x 7
    torch::nn::Linear l1{nullptr}, l2{nullptr}, l3{nullptr};
};
TORCH_MODULE(PosePredictor);

/// What every assembly network reads. The part features do not depend on the noise, so they are
/// computed once per shape and repeated for the S noise samples (rows sample-major: row s * B + b
/// is shape b under sample s, as Batch::repeat).
struct NetInput {
    torch::Tensor points;      ///< B x P x n x 3
    torch::Tensor mask;        ///< B x P bool (true = real)
    torch::Tensor encoding;    ///< B x P x E (E = config.encoding_dim(); may be B x P x 0)
    torch::Tensor noise;       ///< (S * B) x P x noise_dim (may be (S * B) x P x 0)
    std::int64_t samples = 1;  ///< S
};

/// Repeats a B x ... tensor S times along dim 0, sample-major (Batch::repeat's order).
torch::Tensor repeat_samples(const torch::Tensor& t, std::int64_t samples);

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
    std::vector<torch::Tensor> forward(const torch::Tensor& query_features, const torch::Tensor& query_mask,
                                       const torch::Tensor& query_encoding, const torch::Tensor& noise,
                                       const torch::Tensor& memory, const torch::Tensor& memory_poses,
                                       const torch::Tensor& memory_mask);
    ModelConfig config;
    torch::nn::Linear input_proj{nullptr}, memory_pose_proj{nullptr};
    torch::nn::ModuleList layer_proj, layers;
    PosePredictor predictor{nullptr};
};
TORCH_MODULE(InprocessDecoder);

// ---- losses (paper III-C) ----------------------------------------------------------------------

struct LossWeights {
    double translation = 1.0;  ///< lambda_t
    double rotation = 10.0;    ///< lambda_r
    double shape = 1.0;        ///< lambda_s
};

/// Per-shape loss terms (each a B-vector).
struct LossTerms {
    torch::Tensor translation;  ///< mean over real parts of |t - t*|^2
    torch::Tensor rotation;     ///< mean over real parts of Chamfer(R p, R* p)
    torch::Tensor shape;        ///< Chamfer between the assembled shapes over real parts
    torch::Tensor total(const LossWeights& w) const {
        return w.translation * translation + w.rotation * rotation + w.shape * shape;
    }
};

/// Loss terms of predicted poses against ground truth (B x P x 7 each), points B x P x n x 3,
/// mask B x P. Points of padded slots never contribute. The shape Chamfer uses the first
/// `shape_points` points of every part (0 = all n): it costs O((P n)^2) per shape, the part-wise
/// terms only O(P n^2).
LossTerms pose_losses(const torch::Tensor& pred, const torch::Tensor& gt, const torch::Tensor& points,
                      const torch::Tensor& mask, std::int64_t shape_points = 0);

/// Matching of predictions to ground-truth slots inside each equivalence class of >= 2 real
/// parts (REFERENCE.md "Training"): Hungarian assignment on the Chamfer distance between part i
/// posed by the prediction and part j posed by the truth, using the first `match_points` points
/// of each part. No gradient. Returns perm (B x P int64): part i is matched to slot perm[i]
/// (identity outside classes and in padded slots).
torch::Tensor match_assignment(const torch::Tensor& pred, const torch::Tensor& gt, const torch::Tensor& points,
                               const torch::Tensor& equivalence, const torch::Tensor& mask, int match_points = 100);
/// gt reordered by perm: row i becomes gt[perm[i]] (the truth each prediction is compared with).
torch::Tensor gather_slots(const torch::Tensor& gt, const torch::Tensor& perm);
/// pred moved to the slots it was matched to: row perm[i] becomes pred[i].
torch::Tensor scatter_slots(const torch::Tensor& pred, const torch::Tensor& perm);

/// The training objective: every layer supervised after matching, summed over layers, Min-of-N
/// over the S samples (rows sample-major, S * B), mean over the B shapes.
struct ObjectiveResult {
    torch::Tensor loss;         ///< scalar
    torch::Tensor per_shape;    ///< B, the minimum over samples
    torch::Tensor best_sample;  ///< B int64
};
struct ObjectiveOptions {
    LossWeights weights;
    int match_points = 100;        ///< points per part in the matching cost
    std::int64_t shape_points = 0; ///< points per part in the shape Chamfer (0 = all)
};
/// `repeated` is the batch repeated `samples` times (Batch::repeat); its mask may differ from the
/// network's input mask (PartDrop: dropped parts are neither seen nor supervised).
ObjectiveResult min_of_n_objective(const std::vector<torch::Tensor>& layer_poses, const Batch& repeated,
                                   std::int64_t samples, const ObjectiveOptions& options);

// ---- metrics (REFERENCE.md "Metrics") -----------------------------------------------------------

/// Per-shape evaluation of final poses (after matching): SCD over real parts, parts within the
/// PA threshold, contact pairs within the CA threshold.
struct ShapeMetrics {
    torch::Tensor scd;              ///< B float
    torch::Tensor parts_correct;    ///< B int64
    torch::Tensor parts;            ///< B int64
    torch::Tensor contacts_correct; ///< B int64
    torch::Tensor contacts;         ///< B int64
};
ShapeMetrics shape_metrics(const torch::Tensor& pred, const Batch& batch, double pa_threshold = 0.01,
                           double ca_threshold = 0.01, int match_points = 100);
/// B x P x 7 float tensor of per-shape pose matrices (padded with identity up to P rows).
torch::Tensor poses_tensor(const std::vector<io::PoseMatrix>& poses, std::int64_t P);
/// Row b of a B x P x 7 tensor as a parts x 7 PoseMatrix.
io::PoseMatrix pose_matrix(const torch::Tensor& poses, std::int64_t b, std::int64_t parts);

// ---- helpers ------------------------------------------------------------------------------------

/// Network input for a batch: encoding from config; noise (S * B) x P x noise_dim, or undefined
/// for no noise (then samples must be 1 or noise_dim 0).
NetInput make_input(const Batch& batch, const ModelConfig& config, const torch::Tensor& noise,
                    std::int64_t samples = 1);


// ---- distributed data parallel (distributed.cpp) -----------------------------------------------

/// A process group over c10d's ProcessGroupGloo, configured the env:// way: MASTER_ADDR,
/// MASTER_PORT, WORLD_SIZE, RANK (torchrun, Slurm and Kubernetes set them). With WORLD_SIZE unset
/// or 1 it is a single-process no-op.
class DistributedContext {
public:
    /// Throws Error(usage) for malformed variables, Error(input) when the rendezvous fails.
    static std::unique_ptr<DistributedContext> from_env();
    ~DistributedContext();
    int rank() const { return rank_; }
    int world_size() const { return world_; }
    /// Sums the tensors over all ranks, in place (CPU round trip for CUDA tensors).
    void all_reduce_sum(std::vector<torch::Tensor>& tensors);
    /// Copies rank 0's values into every rank's tensors, in place.
    void broadcast_from_root(std::vector<torch::Tensor>& tensors);
    void barrier();

    struct Impl;

private:
    DistributedContext() = default;
    int rank_ = 0;
    int world_ = 1;
    std::unique_ptr<Impl> impl_;
};

// ---- model files (model_file.cpp) -----------------------------------------------------------

/// Every parameter and buffer of `module` as F32 tensors named "<prefix><dotted name>".
void append_module_tensors(torch::nn::Module& module, const std::string& prefix, io::SafetensorsFile& out);
/// Loads the tensors named "<prefix>..." into `module`; every parameter/buffer must be present with
/// the same shape and dtype, and no other "<prefix>" tensor may exist. Throws Error(model)
/// "<what>: tensor '<name>': ..." otherwise.
void load_module_tensors(torch::nn::Module& module, const io::SafetensorsFile& file, const std::string& prefix,
                         const std::string& what);
torch::Tensor tensor_from_named(const io::NamedTensor& t);
io::NamedTensor named_from_tensor(const std::string& name, const torch::Tensor& t);

/// A loaded model file: the network (and decoder for an in-process model) on the CPU.
struct LoadedModel {
    ModelConfig config;
    std::shared_ptr<AssemblyNetImpl> net;
    InprocessDecoder decoder{nullptr};  ///< set for stage "inprocess" models
    nlohmann::json info;                ///< the whole model.json
};

/// Writes <dir>/model.safetensors and <dir>/model.json (architecture, conventions, weights hash,
/// `extra` merged in: dataset, training). Atomic files. Throws Error(output).
void write_model_files(const std::string& dir, AssemblyNetImpl& net, InprocessDecoderImpl* decoder,
                       const nlohmann::json& extra);
/// Loads a model from a run folder or its model.json. Checks the format tag, the config, the
/// weights' SHA-256, and every tensor's name and shape. Throws Error(input) for a missing file,
/// Error(model) for anything that does not fit.
LoadedModel load_model(const std::string& path);

}  // namespace partasm::model
