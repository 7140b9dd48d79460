// AssemblyModel: inference on a loaded model file (model/train/assembly_model.h).
#include "model/train/assembly_model.h"

#include <fmt/format.h>

#include <algorithm>

#include "io/error.h"
#include "model/train/batch.h"
#include "model/train/batch_metrics.h"
#include "model/train/network_file.h"
#include "model/train/networks.h"
#include "model/engine/part_order.h"

namespace partasm::model {

struct AssemblyModel::Impl {
    LoadedModel model;
};

AssemblyModel::AssemblyModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
AssemblyModel::AssemblyModel(AssemblyModel&&) noexcept = default;
AssemblyModel& AssemblyModel::operator=(AssemblyModel&&) noexcept = default;
AssemblyModel::~AssemblyModel() = default;

AssemblyModel AssemblyModel::load(const std::string& path) {
    auto impl = std::make_unique<Impl>();
    impl->model = load_model(path);
    return AssemblyModel(std::move(impl));
}

const ModelConfig& AssemblyModel::config() const { return impl_->model.config; }
const nlohmann::json& AssemblyModel::info() const { return impl_->model.info; }
bool AssemblyModel::has_inprocess_decoder() const { return bool(impl_->model.decoder); }

namespace {

torch::Device pick_device(const std::string& name) {
    const bool cuda = torch::cuda::is_available();
    if (name == "cuda" && !cuda)
        throw Error(ErrorKind::usage, "device cuda: no CUDA device available");
    if (name != "cpu" && name != "cuda" && name != "auto")
        throw Error(ErrorKind::usage, fmt::format("device '{}': expected cpu, cuda or auto", name));
    return (name == "cuda" || (name == "auto" && cuda)) ? torch::Device(torch::kCUDA)
                                                        : torch::Device(torch::kCPU);
}

// Noise of shape position i: S x max_parts x noise_dim from partasm's own stream
// (model/engine/prediction.h shape_noise), the same the inference engine draws.
torch::Tensor shape_noise_tensor(std::uint64_t seed, std::size_t i, int samples,
                                 const ModelConfig& c, bool zero_first = false) {
    std::vector<float> v = shape_noise(seed, i, samples, c.max_parts, c.noise_dim, zero_first);
    return torch::from_blob(v.data(), {samples, c.max_parts, c.noise_dim}, torch::kFloat32).clone();
}

void check_options(const PredictOptions& o) {
    if (o.samples < 1) throw Error(ErrorKind::usage, "predict: samples must be >= 1");
    if (o.batch_size < 1) throw Error(ErrorKind::usage, "predict: batch_size must be >= 1");
}

}  // namespace

std::vector<ShapePrediction> AssemblyModel::predict(
    const std::vector<const io::ShapeRecord*>& given, const PredictOptions& o) const {
    check_options(o);
    torch::NoGradGuard no_grad;
    const ModelConfig& c = impl_->model.config;
    const NetworkOrder order(given, c.part_order, c.points);  // model/engine/part_order.h
    const std::vector<const io::ShapeRecord*>& shapes = order.records();
    const torch::Device device = pick_device(o.device);
    AssemblyNetImpl& net = *impl_->model.net;
    net.to(device);
    net.eval();
    std::vector<ShapePrediction> out(shapes.size());
    const std::int64_t S = o.samples;
    for (std::size_t c0 = 0; c0 < shapes.size(); c0 += static_cast<std::size_t>(o.batch_size)) {
        const std::size_t c1 = std::min(shapes.size(), c0 + static_cast<std::size_t>(o.batch_size));
        std::vector<const io::ShapeRecord*> recs(shapes.begin() + c0, shapes.begin() + c1);
        const Batch batch = make_batch(recs, c.points, c.max_parts).to(device);
        const std::int64_t B = batch.size(), P = batch.slot_count();
        std::vector<torch::Tensor> per_shape;
        for (std::size_t i = c0; i < c1; ++i)
            per_shape.push_back(shape_noise_tensor(o.seed, i, o.samples, c, o.zero_noise_first));
        // (S B) x P x nd, sample-major.
        const torch::Tensor noise =
            torch::stack(per_shape, 1).narrow(2, 0, P).reshape({S * B, P, c.noise_dim}).to(device);
        const std::vector<torch::Tensor> layers = net.forward(make_input(batch, c, noise, S));
        std::vector<torch::Tensor> cpu;
        for (const torch::Tensor& t : layers) cpu.push_back(t.to(torch::kCPU));
        for (std::int64_t b = 0; b < B; ++b) {
            ShapePrediction& pred = out[c0 + static_cast<std::size_t>(b)];
            const auto parts =
                static_cast<std::int64_t>(recs[static_cast<std::size_t>(b)]->part_count());
            pred.poses.resize(static_cast<std::size_t>(S));
            for (std::int64_t s = 0; s < S; ++s)
                for (const torch::Tensor& t : cpu) {
                    pred.poses[s].push_back(pose_matrix(t, s * B + b, parts));
                    order.restore(c0 + static_cast<std::size_t>(b), pred.poses[s].back());
                }
        }
    }
    return out;
}

std::vector<std::vector<io::PoseMatrix>> AssemblyModel::predict_inprocess(
    const std::vector<const io::ShapeRecord*>& given,
    const std::vector<std::vector<bool>>& given_placed, const PredictOptions& o) const {
    check_options(o);
    if (!impl_->model.decoder)
        throw Error(ErrorKind::usage,
                    "predict_inprocess: this model has no in-process decoder (stage assembly)");
    check_placed_masks(given, given_placed);  // model/engine/prediction.h
    torch::NoGradGuard no_grad;
    const ModelConfig& c = impl_->model.config;
    const NetworkOrder order(given, c.part_order, c.points);  // model/engine/part_order.h
    const std::vector<const io::ShapeRecord*>& shapes = order.records();
    std::vector<std::vector<bool>> placed;
    for (std::size_t i = 0; i < given.size(); ++i)
        placed.push_back(order.to_network(i, given_placed[i]));
    const torch::Device device = pick_device(o.device);
    auto* enc = dynamic_cast<AssemblyTransformerImpl*>(impl_->model.net.get());
    InprocessDecoder dec = impl_->model.decoder;
    enc->to(device);
    dec->to(device);
    enc->eval();
    dec->eval();
    std::vector<std::vector<io::PoseMatrix>> out(shapes.size());
    const std::int64_t S = o.samples;
    for (std::size_t c0 = 0; c0 < shapes.size(); c0 += static_cast<std::size_t>(o.batch_size)) {
        const std::size_t c1 = std::min(shapes.size(), c0 + static_cast<std::size_t>(o.batch_size));
        std::vector<const io::ShapeRecord*> recs(shapes.begin() + c0, shapes.begin() + c1);
        Batch batch = make_batch(recs, c.points, c.max_parts);
        const std::int64_t B = batch.size(), P = batch.slot_count();
        torch::Tensor placed_t = torch::zeros({B, P}, torch::kBool);
        for (std::int64_t b = 0; b < B; ++b) {
            const auto& pm = placed[c0 + static_cast<std::size_t>(b)];
            for (std::size_t i = 0; i < pm.size(); ++i)
                placed_t[b][static_cast<std::int64_t>(i)] = bool(pm[i]);
        }
        batch = batch.to(device);
        placed_t = placed_t.to(device);
        const torch::Tensor query = batch.mask & placed_t.logical_not();
        Batch mem = batch;
        mem.mask = batch.mask & placed_t;
        torch::Tensor memory;
        enc->forward_features(make_input(mem, c, {}, 1), memory);
        const torch::Tensor qf = enc->pointnet(batch.points);
        const torch::Tensor enc_q =
            instance_encoding(batch.slots, batch.equivalence, query, c.encoding, c.max_parts);
        std::vector<torch::Tensor> per_shape;
        for (std::size_t i = c0; i < c1; ++i)
            per_shape.push_back(shape_noise_tensor(o.seed, i, o.samples, c, o.zero_noise_first));
        const torch::Tensor noise =
            torch::stack(per_shape, 1).narrow(2, 0, P).reshape({S * B, P, c.noise_dim}).to(device);
        const torch::Tensor pred =
            dec->forward(repeat_samples(qf, S), repeat_samples(query, S), repeat_samples(enc_q, S),
                         noise, repeat_samples(memory, S), repeat_samples(batch.poses, S),
                         repeat_samples(mem.mask, S))
                .back()
                .to(torch::kCPU);
        const torch::Tensor merged =
            torch::where(repeat_samples(query, S).to(torch::kCPU).unsqueeze(-1), pred,
                         repeat_samples(batch.poses, S).to(torch::kCPU));
        for (std::int64_t b = 0; b < B; ++b)
            for (std::int64_t s = 0; s < S; ++s) {
                auto& shape_out = out[c0 + static_cast<std::size_t>(b)];
                shape_out.push_back(pose_matrix(merged, s * B + b,
                                                static_cast<std::int64_t>(recs[b]->part_count())));
                order.restore(c0 + static_cast<std::size_t>(b), shape_out.back());
            }
    }
    return out;
}

}  // namespace partasm::model
