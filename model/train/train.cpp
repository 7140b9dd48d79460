// `partasm train`: the training loop (docs/model.md, "Training").
//
// Determinism: everything random is derived from the seed and the step number, never from a
// running generator: the shape order of epoch e comes from seed and e, the noise and PartDrop of
// step s from seed and s (generated for the whole global batch and sliced per rank). A resumed
// run therefore repeats the uninterrupted one exactly (same thread count), and W processes with
// batch B see the same data and noise as one process with batch W * B.
#include <ATen/CPUGeneratorImpl.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>

#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/error.h"
#include "io/sha256.h"
#include "model/train/metrics.h"
#include "model/train/augment.h"
#include "model/train/batch.h"
#include "model/train/batch_metrics.h"
#include "model/train/distributed.h"
#include "model/train/losses.h"
#include "model/train/network_file.h"
#include "model/train/networks.h"
#include "model/train/train.h"
#include "pipeline/duration.h"
#include "pipeline/random.h"
#include "model/engine/part_order.h"

namespace partasm::model {
namespace fs = std::filesystem;

void set_thread_count(int threads) {
    if (threads > 0) {
        torch::set_num_threads(threads);
        // Inter-op parallelism is unused by the trainer; one pool keeps the cores for intra-op.
        try {
            torch::set_num_interop_threads(1);
        } catch (const c10::Error&) {
            // Already set (only allowed once per process): harmless.
        }
    }
}

namespace {

constexpr const char* kCheckpointTag = "partasm-checkpoint";
constexpr int kCheckpointVersion = 1;
// Options that may change between a run and its --resume (they do not change the trajectory,
// except epochs, which stretches the learning-rate schedule: documented).
const char* const kResumeMutable[] = {"epochs",   "max_steps", "max_minutes", "checkpoint_minutes",
                                      "progress", "device"};

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }

using pipeline::format_duration;

// Decorrelated seeds for (seed, stream, index), by SplitMix64 mixing.
std::uint64_t mix(std::uint64_t x) { return pipeline::mix64(x); }
std::uint64_t derive_seed(std::int64_t seed, std::uint64_t stream, std::uint64_t index) {
    return mix(mix(mix(static_cast<std::uint64_t>(seed)) ^ stream) ^ index);
}

// Fisher-Yates with mt19937_64 (std::shuffle's algorithm is implementation-defined).
std::vector<std::size_t> epoch_order(std::size_t n, std::int64_t seed, std::int64_t epoch) {
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::mt19937_64 rng(derive_seed(seed, 1, static_cast<std::uint64_t>(epoch)));
    for (std::size_t i = n; i > 1; --i) {
        const std::size_t j = static_cast<std::size_t>(rng() % i);
        std::swap(order[i - 1], order[j]);
    }
    return order;
}

at::Generator step_generator(std::int64_t seed, std::uint64_t stream, std::uint64_t step) {
    return at::detail::createCPUGenerator(derive_seed(seed, stream, step));
}

// Keeps the first `points` points of every part and drops what training never reads.
io::ShapeRecord compact(io::ShapeRecord r, int points) {
    for (io::PointMatrix& m : r.points)
        if (m.rows() > points) m = m.topRows(points).eval();
    r.normals.clear();
    r.part_labels.assign(r.part_count(), "");
    r.source.clear();
    return r;
}

struct Split {
    std::vector<io::ShapeRecord> shapes;
    std::size_t skipped = 0;
};

Split load_split(const io::DatasetReader& reader, const std::string& split, const TrainOptions& o,
                 std::size_t limit) {
    Split out;
    std::vector<std::size_t> idx = reader.indices(split);
    if (limit > 0 && idx.size() > limit) idx.resize(limit);
    for (std::size_t i : idx) {
        io::ShapeRecord r;
        try {
            r = reader.read(i);
        } catch (const Error& e) {
            spdlog::warn("skipping shape {}: {}", reader.manifest().shapes[i].id, e.what());
            ++out.skipped;
            continue;
        }
        if (static_cast<int>(r.part_count()) > o.model.max_parts || r.part_count() == 0) {
            spdlog::warn("skipping {}: {} parts (the model takes 1..{})", r.shape_id,
                         r.part_count(), o.model.max_parts);
            ++out.skipped;
            continue;
        }
        if (static_cast<int>(r.points_per_part()) < o.model.points)
            throw Error(
                ErrorKind::usage,
                fmt::format(
                    "--points {}: {} has only {} points per part (preprocess with more, or lower "
                    "--points)",
                    o.model.points, r.shape_id, r.points_per_part()));
        io::ShapeRecord c = compact(std::move(r), o.model.points);
        // The network's part order (model/engine/part_order.h): the same permutation inference
        // applies.
        if (o.model.part_order == "size")
            c = io::permute_parts(c, size_part_order(c, o.model.points));
        out.shapes.push_back(std::move(c));
    }
    return out;
}

// Trainable parameters with their full names ("net.pointnet.l1.weight").
struct NamedParams {
    std::vector<std::string> names;
    std::vector<torch::Tensor> params;
};

NamedParams trainable(torch::nn::Module& net, torch::nn::Module* decoder, bool decoder_only) {
    NamedParams out;
    if (!decoder_only)
        for (const auto& p : net.named_parameters(true)) {
            out.names.push_back("net." + p.key());
            out.params.push_back(p.value());
        }
    if (decoder)
        for (const auto& p : decoder->named_parameters(true)) {
            out.names.push_back("decoder." + p.key());
            out.params.push_back(p.value());
        }
    return out;
}

// AdamW (Loshchilov & Hutter), written out so that its state is plain tensors in the checkpoint;
// the same arithmetic as torch.optim.AdamW (amsgrad off).
struct AdamW {
    std::vector<torch::Tensor> m, v;
    std::int64_t t = 0;
    double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;

    void init(const std::vector<torch::Tensor>& params) {
        m.clear();
        v.clear();
        for (const torch::Tensor& p : params) {
            m.push_back(torch::zeros_like(p));
            v.push_back(torch::zeros_like(p));
        }
    }
    void step(const std::vector<torch::Tensor>& params, double lr, double wd) {
        torch::NoGradGuard no_grad;
        ++t;
        const double bc1 = 1.0 - std::pow(beta1, static_cast<double>(t));
        const double bc2 = 1.0 - std::pow(beta2, static_cast<double>(t));
        for (std::size_t i = 0; i < params.size(); ++i) {
            torch::Tensor p = params[i];
            const torch::Tensor g = p.grad();
            if (!g.defined()) continue;
            p.mul_(1.0 - lr * wd);
            m[i].mul_(beta1).add_(g, 1.0 - beta1);
            v[i].mul_(beta2).addcmul_(g, g, 1.0 - beta2);
            const torch::Tensor denom = (v[i].sqrt() / std::sqrt(bc2)).add_(eps);
            p.addcdiv_(m[i], denom, -lr / bc1);
        }
    }
};

double learning_rate(const TrainOptions& o, std::int64_t step, std::int64_t total_steps,
                     std::int64_t steps_per_epoch) {
    double lr = o.lr;
    if (o.lr_schedule == "cosine") {
        const double progress =
            total_steps > 0 ? static_cast<double>(step) / static_cast<double>(total_steps) : 0.0;
        lr *= 0.5 * (1.0 + std::cos(M_PI * std::min(1.0, progress)));
    } else if (o.lr_schedule == "step") {
        const std::int64_t epoch = step / std::max<std::int64_t>(1, steps_per_epoch);
        lr *= std::pow(o.lr_gamma, static_cast<double>(epoch / o.lr_step_epochs));
    }
    if (o.warmup_steps > 0 && step < o.warmup_steps)
        lr *= static_cast<double>(step + 1) / static_cast<double>(o.warmup_steps);
    return lr;
}

// The per-step inputs that come from randomness: noise (S x Bg x max_parts x nd) and the PartDrop
// keep-mask (Bg x max_parts), for the whole global batch.
struct StepRandom {
    torch::Tensor noise;
    torch::Tensor keep;
};

StepRandom step_random(const TrainOptions& o, std::int64_t step, std::int64_t global_batch) {
    StepRandom r;
    const ModelConfig& c = o.model;
    at::Generator gen = step_generator(o.seed, 2, static_cast<std::uint64_t>(step));
    r.noise =
        torch::randn({o.samples, global_batch, c.max_parts, c.noise_dim}, gen, torch::kFloat32);
    if (o.part_drop > 0 || o.stage == "inprocess")
        r.keep = torch::rand({global_batch, c.max_parts}, gen, torch::kFloat32);
    return r;
}

/// How the loop shows progress (rank 0 only): a bar redrawn on stderr, or log lines.
struct ProgressMode {
    bool bar = false, lines = false;
};

/// The training loop's running state between steps.
struct LoopState {
    using clock = std::chrono::steady_clock;
    clock::time_point t_start, t_ckpt, t_bar;
    std::int64_t start_step = 0, stop_at = 0, shapes_seen = 0;
    double epoch_loss = 0.0;  // the epoch's steps before a resume count in its mean
    std::int64_t epoch_steps = 0;
};

/// Sets g_stop on SIGINT and SIGTERM while it lives; restores the previous handlers.
class StopSignals {
public:
    StopSignals()
        : old_int_(std::signal(SIGINT, on_stop_signal)),
          old_term_(std::signal(SIGTERM, on_stop_signal)) {}
    ~StopSignals() {
        std::signal(SIGINT, old_int_);
        std::signal(SIGTERM, old_term_);
    }
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;

private:
    using Handler = void (*)(int);
    Handler old_int_, old_term_;
};

class Trainer {
public:
    explicit Trainer(const TrainOptions& options)
        : o_(options), augment_{options.augment_flip,    options.augment_scale,
                                options.augment_noise,   options.augment_merge,
                                options.augment_stretch, options.augment_mirror,
                                options.augment_drop,    options.augment_thicken} {}
    TrainSummary run();

private:
    /// Checks the run folder against --resume and creates it (rank 0).
    void prepare_run_folder();
    /// Loads the checkpoint with --resume (else writes train_config.json) and opens the log;
    /// returns the step to start at and the resumed epoch's logged losses in `state`.
    std::int64_t start_or_resume(LoopState& state);
    ProgressMode progress_mode() const;
    /// Logs one step to metrics.jsonl and, when due, to the progress display.
    void report_step(const ProgressMode& progress, LoopState& state, std::int64_t step,
                     std::int64_t epoch, double loss, std::int64_t shapes, double step_seconds);
    /// At the end of an epoch: validation when due, its log line and summary figures.
    void end_epoch(const ProgressMode& progress, LoopState& state, std::int64_t step,
                   TrainSummary& summary);
    /// Writes checkpoint and model when due or when any rank got a stop signal; returns
    /// whether to stop.
    bool checkpoint_or_stop(LoopState& state, std::int64_t step, TrainSummary& summary);
    void setup_device();
    void load_data();
    void build_model();
    void save_checkpoint(std::int64_t step);
    std::int64_t load_checkpoint();
    void write_model(std::int64_t step);
    double train_step(std::int64_t step, std::int64_t epoch, std::int64_t k,
                      std::int64_t& shapes_out);
    /// Validation over every val shape; `by_source[k]`: the shapes of data set k alone. Stage
    /// inprocess: validate_inprocess.
    MetricTotals validate(std::int64_t step, std::vector<MetricTotals>* by_source = nullptr);
    /// The decoder's own validation (paper Eq. 12, as eval's in-process table): each part of
    /// each val shape of >= 2 parts removed in turn and placed by the decoder, zero noise, among
    /// the others at their true poses. PA: removed parts placed right; CA: the contact pairs
    /// involving them; SCD: the shape with that part predicted, averaged over its parts.
    MetricTotals validate_inprocess(std::vector<MetricTotals>* by_source);
    void log_line(const nlohmann::json& j);
    nlohmann::json val_by_source_json(const std::vector<MetricTotals>& by_source) const;
    /// Opens metrics.jsonl; on resume drops lines after resume_step and returns the sum and count
    /// of the losses already logged for the epoch the run resumes in.
    std::pair<double, std::int64_t> prepare_log(std::int64_t resume_step);
    std::vector<const io::ShapeRecord*> global_chunk(std::int64_t epoch, std::int64_t k) const;

    TrainOptions o_;
    AugmentOptions augment_;
    std::unique_ptr<DistributedContext> dist_;
    torch::Device device_{torch::kCPU};
    struct SourceInfo {
        std::string manifest_sha;
        std::size_t train = 0, val = 0;  // distinct shapes loaded
    };
    std::vector<io::ShapeRecord> train_, val_;
    std::vector<std::size_t> train_index_;  // an epoch's entries (repeats included) -> train_
    std::vector<std::size_t> val_source_;   // val_[i] comes from o_.data[val_source_[i]]
    std::vector<SourceInfo> sources_;
    std::shared_ptr<AssemblyNetImpl> net_;
    InprocessDecoder decoder_{nullptr};
    NamedParams params_;
    AdamW adam_;
    std::int64_t steps_per_epoch_ = 0, total_steps_ = 0, global_batch_ = 0;
    bool rank0_ = true;
    nlohmann::json last_val_ = nullptr;
    std::unique_ptr<std::ofstream> log_;
    double logged_last_loss_ = std::nan("");  // the last step loss in the log kept on resume
};

void Trainer::setup_device() {
    const bool cuda = torch::cuda::is_available();
    if (o_.device == "cuda" && !cuda)
        throw Error(ErrorKind::usage, "--device cuda: this libtorch has no CUDA device available");
    device_ = (o_.device == "cuda" || (o_.device == "auto" && cuda)) ? torch::Device(torch::kCUDA)
                                                                     : torch::Device(torch::kCPU);
}

void Trainer::load_data() {
    if (o_.data.empty()) throw Error(ErrorKind::usage, "--data: at least one data set is needed");
    for (std::size_t k = 0; k < o_.data.size(); ++k) {
        const DataSource& src = o_.data[k];
        if (src.repeat < 1)
            throw Error(ErrorKind::usage,
                        fmt::format("--data-repeat {} for {}: must be >= 1", src.repeat, src.path));
        const io::DatasetReader reader(src.path);
        SourceInfo info;
        info.manifest_sha = io::sha256_files({(fs::path(src.path) / "manifest.json").string()});
        Split tr = load_split(reader, "train", o_, static_cast<std::size_t>(o_.max_shapes));
        Split va = load_split(reader, "val", o_, static_cast<std::size_t>(o_.val_shapes));
        info.train = tr.shapes.size();
        info.val = va.shapes.size();
        if (tr.skipped + va.skipped > 0)
            spdlog::warn("{}: {} shapes skipped ({} train, {} val)", src.path,
                         tr.skipped + va.skipped, tr.skipped, va.skipped);
        if (tr.shapes.empty())
            throw Error(ErrorKind::input,
                        fmt::format("{}: no usable shapes in the train split", src.path));
        for (io::ShapeRecord& r : tr.shapes) {
            for (int c = 0; c < src.repeat; ++c) train_index_.push_back(train_.size());
            train_.push_back(std::move(r));
        }
        for (io::ShapeRecord& r : va.shapes) {
            val_source_.push_back(k);
            val_.push_back(std::move(r));
        }
        sources_.push_back(info);
    }
    global_batch_ = static_cast<std::int64_t>(o_.batch_size) * dist_->world_size();
    const auto n = static_cast<std::int64_t>(train_index_.size());
    steps_per_epoch_ = (n + global_batch_ - 1) / global_batch_;
    total_steps_ = steps_per_epoch_ * o_.epochs;
    if (rank0_)
        spdlog::info(
            "train: {} shapes per epoch ({} distinct, {} data set(s); {} val), {} steps per epoch, "
            "batch {} "
            "x {} process(es), {} on {}",
            n, train_.size(), o_.data.size(), val_.size(), steps_per_epoch_, o_.batch_size,
            dist_->world_size(), to_string(o_.model.architecture), device_.str());
}

void Trainer::build_model() {
    torch::manual_seed(static_cast<std::uint64_t>(o_.seed));
    if (o_.stage == "inprocess") {
        LoadedModel init = load_model(o_.init);
        if (init.config.architecture != Architecture::transformer)
            throw Error(ErrorKind::usage,
                        "--init: the in-process decoder needs a transformer model");
        // The encoder's architecture comes from the assembly model; only the decoder's own
        // options (decoder_layers) are taken from this run.
        ModelConfig c = init.config;
        c.decoder_layers = o_.model.decoder_layers;
        o_.model = c;
        net_ = init.net;
        decoder_ = InprocessDecoder(o_.model);
        if (!o_.decoder_init.empty()) {
            LoadedModel from = load_model(o_.decoder_init);
            if (!from.decoder)
                throw Error(ErrorKind::usage,
                            o_.decoder_init + ": --decoder-init needs a model with an in-process "
                                              "decoder (stage inprocess)");
            // Through the safetensors layout, so that names and shapes are checked one by one.
            io::SafetensorsFile weights;
            append_module_tensors(*from.decoder, "decoder.", weights);
            load_module_tensors(*decoder_, weights, "decoder.", o_.decoder_init);
            if (rank0_) spdlog::info("decoder starts from {}", o_.decoder_init);
        }
        for (auto& p : net_->parameters())
            p.set_requires_grad(false);  // frozen encoder (paper IV-B)
        net_->eval();
    } else if (!o_.init.empty()) {
        // Fine-tuning: the architecture and the encoder weights of the given model; a decoder it
        // may have is left out (stage assembly trains the encoder only).
        LoadedModel init = load_model(o_.init);
        ModelConfig c = init.config;
        c.decoder_layers = o_.model.decoder_layers;
        o_.model = c;
        net_ = init.net;
        for (auto& p : net_->parameters()) p.set_requires_grad(true);
        if (rank0_)
            spdlog::info("fine-tuning {} ({} layers, d_model {})", o_.init, c.layers, c.d_model);
    } else {
        net_ = make_network(o_.model);
    }
    net_->to(device_);
    if (decoder_) decoder_->to(device_);
    params_ = trainable(*net_, decoder_ ? decoder_.ptr().get() : nullptr, o_.stage == "inprocess");
    // Every rank starts from rank 0's weights (identical by seed anyway; this guards against a
    // differing libtorch build).
    dist_->broadcast_from_root(params_.params);
    adam_.init(params_.params);
}

void Trainer::save_checkpoint(std::int64_t step) {
    if (!rank0_) return;
    io::SafetensorsFile file;
    append_module_tensors(*net_, "net.", file);
    if (decoder_) append_module_tensors(*decoder_, "decoder.", file);
    for (std::size_t i = 0; i < params_.names.size(); ++i) {
        file.tensors.push_back(named_from_tensor("adam.m." + params_.names[i], adam_.m[i]));
        file.tensors.push_back(named_from_tensor("adam.v." + params_.names[i], adam_.v[i]));
    }
    file.metadata["format"] = kCheckpointTag;
    file.metadata["format_version"] = std::to_string(kCheckpointVersion);
    file.metadata["step"] = std::to_string(step);
    file.metadata["adam_t"] = std::to_string(adam_.t);
    file.metadata["options"] = train_options_json(o_).dump();
    file.metadata["last_validation"] = last_val_.dump();
    io::write_safetensors((fs::path(o_.out) / "checkpoint.safetensors").string(), file);
}

std::int64_t Trainer::load_checkpoint() {
    const std::string path = (fs::path(o_.out) / "checkpoint.safetensors").string();
    const io::SafetensorsFile file = io::read_safetensors(path);
    auto meta = [&](const char* key) -> std::string {
        auto it = file.metadata.find(key);
        if (it == file.metadata.end())
            throw Error(ErrorKind::format,
                        fmt::format("{}: not a partasm checkpoint (no '{}')", path, key));
        return it->second;
    };
    if (meta("format") != kCheckpointTag ||
        meta("format_version") != std::to_string(kCheckpointVersion))
        throw Error(ErrorKind::format, fmt::format("{}: not a version {} partasm checkpoint", path,
                                                   kCheckpointVersion));
    nlohmann::json saved = nlohmann::json::parse(meta("options"), nullptr, false);
    if (!saved.is_object())
        throw Error(ErrorKind::format, fmt::format("{}: unreadable options", path));
    // Runs started before part_order existed saw the data set's order (model/engine/part_order.h).
    if (!saved.contains("part_order")) saved["part_order"] = "dataset";
    const nlohmann::json now = train_options_json(o_);
    for (const auto& [key, value] : saved.items()) {
        bool mutable_key = false;
        for (const char* k : kResumeMutable) mutable_key = mutable_key || key == k;
        if (mutable_key || key == "init" || key == "decoder_init") continue;
        if (!now.contains(key) || now[key] != value)
            throw Error(
                ErrorKind::usage,
                fmt::format(
                    "--resume: option '{}' was {} in {}, now {} (resume with the same options or "
                    "--config)",
                    key, value.dump(), o_.out, now.contains(key) ? now[key].dump() : "absent"));
    }
    load_module_tensors(*net_, file, "net.", path);
    if (decoder_) load_module_tensors(*decoder_, file, "decoder.", path);
    torch::NoGradGuard no_grad;
    for (std::size_t i = 0; i < params_.names.size(); ++i) {
        for (auto [prefix, dst] :
             {std::pair{"adam.m.", &adam_.m[i]}, std::pair{"adam.v.", &adam_.v[i]}}) {
            const std::string name = prefix + params_.names[i];
            const io::NamedTensor* t = file.find(name);
            if (!t)
                throw Error(ErrorKind::format,
                            fmt::format("{}: tensor '{}' is missing", path, name));
            torch::Tensor v = with_context(path, [&] { return tensor_from_named(*t); });
            if (v.sizes() != dst->sizes())
                throw Error(ErrorKind::format,
                            fmt::format("{}: tensor '{}' has the wrong shape", path, name));
            dst->copy_(v.to(dst->device()));
        }
    }
    try {
        adam_.t = std::stoll(meta("adam_t"));
        last_val_ = nlohmann::json::parse(meta("last_validation"), nullptr, false);
        if (last_val_.is_discarded()) last_val_ = nullptr;
        return std::stoll(meta("step"));
    } catch (const std::logic_error&) {
        throw Error(ErrorKind::format, fmt::format("{}: malformed step counters", path));
    }
}

void Trainer::write_model(std::int64_t step) {
    if (!rank0_) return;
    nlohmann::json extra;
    nlohmann::json sources = nlohmann::json::array();
    for (std::size_t k = 0; k < o_.data.size(); ++k)
        sources.push_back({{"path", fs::absolute(o_.data[k].path).string()},
                           {"manifest_sha256", sources_[k].manifest_sha},
                           {"repeat", o_.data[k].repeat},
                           {"train_shapes", sources_[k].train},
                           {"val_shapes", sources_[k].val}});
    // "path" and "manifest_sha256" name the first data set (the fields of single-source files).
    extra["dataset"] = {{"path", sources[0]["path"]},
                        {"manifest_sha256", sources_[0].manifest_sha},
                        {"train_shapes", train_.size()},
                        {"val_shapes", val_.size()},
                        {"sources", sources}};
    extra["training"] = {
        {"steps", step},
        {"epochs", static_cast<double>(step) / static_cast<double>(steps_per_epoch_)},
        {"options", train_options_json(o_)},
        {"last_validation", last_val_}};
    write_model_files(o_.out, *net_, decoder_ ? decoder_.ptr().get() : nullptr, extra);
}

std::pair<double, std::int64_t> Trainer::prepare_log(std::int64_t resume_step) {
    std::pair<double, std::int64_t> epoch_sum{0.0, 0};
    if (!rank0_) return epoch_sum;
    const std::string path = (fs::path(o_.out) / "metrics.jsonl").string();
    // On resume, drop the lines written after the checkpoint (those steps are redone).
    if (resume_step >= 0 && fs::exists(path)) {
        const std::int64_t epoch = resume_step / steps_per_epoch_ + 1;  // 1-based epoch resumed in
        std::ifstream in(path);
        std::string line, kept;
        while (std::getline(in, line)) {
            const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
            if (!j.is_object() || j.value("step", std::int64_t{-1}) > resume_step) continue;
            kept += line + "\n";
            if (!j.contains("val_pa") && j.contains("loss") && j["loss"].is_number())
                logged_last_loss_ = j["loss"].get<double>();
            if (!j.contains("val_pa") && j.value("epoch", std::int64_t{0}) == epoch &&
                j.contains("loss") && j["loss"].is_number()) {
                epoch_sum.first += j["loss"].get<double>();
                ++epoch_sum.second;
            }
        }
        io::write_file_atomic(path, kept);
    }
    log_ = std::make_unique<std::ofstream>(path, std::ios::app);
    if (!*log_) throw Error(ErrorKind::output, fmt::format("{}: cannot open for writing", path));
    return epoch_sum;
}

void Trainer::log_line(const nlohmann::json& j) {
    if (!log_) return;
    *log_ << j.dump() << "\n";
    log_->flush();
}

std::vector<const io::ShapeRecord*> Trainer::global_chunk(std::int64_t epoch,
                                                          std::int64_t k) const {
    const std::vector<std::size_t> order = epoch_order(train_index_.size(), o_.seed, epoch);
    const auto n = static_cast<std::int64_t>(order.size());
    std::vector<const io::ShapeRecord*> out;
    for (std::int64_t i = k * global_batch_; i < std::min(n, (k + 1) * global_batch_); ++i)
        out.push_back(&train_[train_index_[order[static_cast<std::size_t>(i)]]]);
    return out;
}

double Trainer::train_step(std::int64_t step, std::int64_t epoch, std::int64_t k,
                           std::int64_t& shapes_out) {
    const std::vector<const io::ShapeRecord*> chunk = global_chunk(epoch, k);
    const auto G = static_cast<std::int64_t>(chunk.size());
    const std::int64_t per_rank = (G + dist_->world_size() - 1) / dist_->world_size();
    const std::int64_t b0 = std::min(G, per_rank * dist_->rank()), b1 = std::min(G, b0 + per_rank);
    shapes_out = G;
    const StepRandom rnd = step_random(o_, step, global_batch_);
    const std::int64_t S = o_.samples;
    for (torch::Tensor& p : params_.params)
        if (p.grad().defined()) p.mutable_grad().zero_();

    torch::Tensor loss_sum = torch::zeros({1});
    if (b1 > b0) {
        std::vector<const io::ShapeRecord*> local(chunk.begin() + b0, chunk.begin() + b1);
        // Augmented copies, seeded by (seed, step, position in the global batch): the same for any
        // number of processes and after a resume.
        std::vector<io::ShapeRecord> augmented;
        if (augment_.active() || o_.slot_shuffle > 0) {
            augmented.reserve(local.size());
            for (std::size_t i = 0; i < local.size(); ++i) {
                std::mt19937_64 rng(derive_seed(o_.seed, 4,
                                                static_cast<std::uint64_t>(step) * 1000003u +
                                                    static_cast<std::uint64_t>(b0) + i));
                io::ShapeRecord r = augment_shape(*local[i], augment_, rng);
                if (o_.model.part_order == "size")
                    r = io::permute_parts(r, size_part_order(r, o_.model.points));
                if (o_.slot_shuffle > 0 &&
                    static_cast<double>(rng() >> 11) * 0x1.0p-53 < o_.slot_shuffle) {
                    // Slots (and the class ids numbered by them) in a random order: the slot
                    // one-hot then tells parts apart without telling their size rank.
                    std::vector<std::size_t> order(r.part_count());
                    std::iota(order.begin(), order.end(), std::size_t(0));
                    for (std::size_t k = order.size(); k > 1; --k)
                        std::swap(order[k - 1], order[std::size_t(rng() % k)]);
                    r = io::permute_parts(r, order);
                }
                augmented.push_back(std::move(r));
            }
            for (std::size_t i = 0; i < local.size(); ++i) local[i] = &augmented[i];
        }
        const Batch cpu = make_batch(local, o_.model.points, o_.model.max_parts);
        const std::int64_t B = cpu.size(), P = cpu.slot_count();
        Batch batch = cpu.to(device_);
        const torch::Tensor noise = rnd.noise.slice(1, b0, b1)
                                        .narrow(2, 0, P)
                                        .reshape({S * B, P, o_.model.noise_dim})
                                        .to(device_);
        ObjectiveOptions obj;
        obj.weights = {o_.weight_translation, o_.weight_rotation, o_.weight_shape};
        obj.match_points = o_.match_points;
        obj.shape_points = o_.shape_loss_points;
        torch::Tensor per_shape;
        if (o_.stage == "inprocess") {
            // One part per shape is placed by the decoder; the encoder sees the others.
            const torch::Tensor u = rnd.keep.slice(0, b0, b1).narrow(1, 0, P).to(device_);
            const torch::Tensor score = u.masked_fill(batch.mask.logical_not(), 2.0);
            const torch::Tensor pick = std::get<1>(score.min(1));  // B
            const torch::Tensor query = torch::one_hot(pick, P).to(torch::kBool) & batch.mask;
            const torch::Tensor placed = batch.mask & query.logical_not();
            Batch mem = batch;
            mem.mask = placed;
            torch::Tensor memory;
            {
                torch::NoGradGuard no_grad;
                const NetInput in = make_input(mem, o_.model, {}, 1);
                auto* enc = dynamic_cast<AssemblyTransformerImpl*>(net_.get());
                enc->forward_features(in, memory);
            }
            auto* enc = dynamic_cast<AssemblyTransformerImpl*>(net_.get());
            torch::Tensor qf;
            {
                torch::NoGradGuard no_grad;
                qf = enc->pointnet(batch.points);
            }
            const torch::Tensor enc_q = instance_encoding(batch.slots, batch.equivalence, query,
                                                          o_.model.encoding, o_.model.max_parts);
            const auto layer_poses =
                decoder_->forward(repeat_samples(qf, S), repeat_samples(query, S),
                                  repeat_samples(enc_q, S), noise, repeat_samples(memory, S),
                                  repeat_samples(batch.poses, S), repeat_samples(placed, S));
            Batch rep = batch.repeat(S);
            rep.mask = repeat_samples(query, S);
            per_shape = min_of_n_objective(layer_poses, rep, S, obj).per_shape;
        } else {
            Batch input = batch;
            if (o_.part_drop > 0) {
                // PartDrop (paper III-A): each real part is hidden with probability part_drop (at
                // least one part stays); dropped parts are neither seen nor supervised.
                const torch::Tensor u = rnd.keep.slice(0, b0, b1).narrow(1, 0, P).to(device_);
                torch::Tensor keep = (u >= o_.part_drop) & batch.mask;
                const torch::Tensor first =
                    torch::one_hot(std::get<1>(u.masked_fill(batch.mask.logical_not(), 2.0).min(1)),
                                   P)
                        .to(torch::kBool);
                keep = keep | (first & (keep.sum(1, true) == 0));
                input.mask = keep;
            }
            const NetInput in = make_input(input, o_.model, noise, S);
            const auto layer_poses = net_->forward(in);
            Batch rep = batch.repeat(S);
            rep.mask = repeat_samples(input.mask, S);
            per_shape = min_of_n_objective(layer_poses, rep, S, obj).per_shape;
        }
        // Sum over this rank's shapes / the global batch: the all-reduced gradient is that of the
        // mean over the global batch.
        const torch::Tensor loss = per_shape.sum() / static_cast<double>(G);
        loss.backward();
        loss_sum = loss.detach().to(torch::kCPU).reshape({1});
    }
    std::vector<torch::Tensor> grads;
    for (torch::Tensor& p : params_.params) {
        if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
        grads.push_back(p.grad());
    }
    grads.push_back(loss_sum);
    dist_->all_reduce_sum(grads);
    if (o_.grad_clip > 0) torch::nn::utils::clip_grad_norm_(params_.params, o_.grad_clip);
    adam_.step(params_.params, learning_rate(o_, step, total_steps_, steps_per_epoch_),
               o_.weight_decay);
    const double loss = loss_sum.item<double>();
    if (!std::isfinite(loss))
        throw Error(ErrorKind::model,
                    fmt::format("step {}: the loss is {} (try a lower --lr or --grad-clip)",
                                step + 1, loss));
    return loss;
}

MetricTotals Trainer::validate_inprocess(std::vector<MetricTotals>* by_source) {
    MetricTotals totals;
    torch::NoGradGuard no_grad;
    auto* enc = dynamic_cast<AssemblyTransformerImpl*>(net_.get());
    PARTASM_ASSERT(enc && decoder_, "validate_inprocess: needs the transformer and a decoder");
    decoder_->eval();
    for (std::size_t v = 0; v < val_.size(); ++v) {
        const io::ShapeRecord& r = val_[v];
        const std::int64_t p = static_cast<std::int64_t>(r.part_count());
        if (p < 2) continue;  // nothing to place its one part among (as eval)
        // Copy i of the shape asks for part i; the encoder sees the others.
        const std::vector<const io::ShapeRecord*> copies(static_cast<std::size_t>(p), &r);
        const Batch batch = make_batch(copies, o_.model.points, o_.model.max_parts).to(device_);
        const std::int64_t P = batch.slot_count();
        const torch::Tensor query =
            torch::eye(P, torch::TensorOptions().dtype(torch::kBool).device(device_))
                .narrow(0, 0, p) &
            batch.mask;
        Batch mem = batch;
        mem.mask = batch.mask & query.logical_not();
        torch::Tensor memory;
        enc->forward_features(make_input(mem, o_.model, {}, 1), memory);
        const torch::Tensor qf = enc->pointnet(batch.points);
        const torch::Tensor enc_q = instance_encoding(batch.slots, batch.equivalence, query,
                                                      o_.model.encoding, o_.model.max_parts);
        const torch::Tensor noise =
            torch::zeros({p, P, o_.model.noise_dim},
                         torch::TensorOptions().dtype(torch::kFloat32).device(device_));
        const torch::Tensor pred =
            decoder_->forward(qf, query, enc_q, noise, memory, batch.poses, mem.mask).back();
        const torch::Tensor merged = torch::where(query.unsqueeze(-1), pred, batch.poses);
        // Scored as eval scores its in-process table (score_shapes on the posed copies).
        std::vector<io::PoseMatrix> poses;
        for (std::int64_t i = 0; i < p; ++i) poses.push_back(pose_matrix(merged, i, p));
        MetricOptions mo;
        mo.points = o_.model.points;
        const ShapeScore sc = inprocess_score(r, score_shapes(copies, poses, mo));
        totals.add(sc);
        if (by_source) (*by_source)[val_source_[v]].add(sc);
    }
    decoder_->train();
    return totals;
}

MetricTotals Trainer::validate(std::int64_t step, std::vector<MetricTotals>* by_source) {
    MetricTotals totals;
    if (by_source) by_source->assign(o_.data.size(), MetricTotals{});
    if (val_.empty()) return totals;
    if (o_.stage == "inprocess" && decoder_) return validate_inprocess(by_source);
    torch::NoGradGuard no_grad;
    net_->eval();
    const std::int64_t S = o_.val_samples;
    constexpr std::size_t kChunk = 16;
    for (std::size_t c0 = 0; c0 < val_.size(); c0 += kChunk) {
        std::vector<const io::ShapeRecord*> recs;
        for (std::size_t i = c0; i < std::min(val_.size(), c0 + kChunk); ++i)
            recs.push_back(&val_[i]);
        const Batch batch = make_batch(recs, o_.model.points, o_.model.max_parts).to(device_);
        const std::int64_t B = batch.size(), P = batch.slot_count();
        // Fixed validation noise (seed stream 3, chunk index): every validation sees the same.
        at::Generator gen = step_generator(o_.seed, 3, c0);
        const torch::Tensor noise =
            torch::randn({S * B, P, o_.model.noise_dim}, gen, torch::kFloat32).to(device_);
        torch::Tensor final_poses =
            net_->forward(make_input(batch, o_.model, noise, S)).back();  // (S B) x P x 7
        // Best sample per shape by SCD, then its PA and CA (one assembly per shape).
        std::vector<ShapeMetrics> per_sample;
        for (std::int64_t s = 0; s < S; ++s)
            per_sample.push_back(shape_metrics(final_poses.slice(0, s * B, (s + 1) * B), batch));
        for (std::int64_t b = 0; b < B; ++b) {
            std::int64_t best = 0;
            for (std::int64_t s = 1; s < S; ++s)
                if (per_sample[s].scd[b].item<double>() < per_sample[best].scd[b].item<double>())
                    best = s;
            const ShapeMetrics& m = per_sample[best];
            ShapeScore sc;
            sc.scd = m.scd[b].item<double>();
            sc.parts_correct = static_cast<int>(m.parts_correct[b].item<std::int64_t>());
            sc.parts = static_cast<int>(m.parts[b].item<std::int64_t>());
            sc.contacts_correct = static_cast<int>(m.contacts_correct[b].item<std::int64_t>());
            sc.contacts_correct_sym =
                static_cast<int>(m.contacts_correct_sym[b].item<std::int64_t>());
            sc.contacts = static_cast<int>(m.contacts[b].item<std::int64_t>());
            totals.add(sc);
            if (by_source) (*by_source)[val_source_[c0 + static_cast<std::size_t>(b)]].add(sc);
        }
        (void)P;
    }
    if (o_.stage != "inprocess") net_->train();
    (void)step;
    return totals;
}

void Trainer::prepare_run_folder() {
    const fs::path out(o_.out);
    const fs::path ckpt = out / "checkpoint.safetensors";
    if (o_.resume && !fs::exists(ckpt))
        throw Error(ErrorKind::usage,
                    fmt::format("--resume: {} has no checkpoint.safetensors", o_.out));
    if (!o_.resume && rank0_ && fs::exists(out) && !fs::is_empty(out))
        throw Error(
            ErrorKind::usage,
            fmt::format("{}: the run folder exists and is not empty (use --resume to continue it)",
                        o_.out));
    if (rank0_) {
        std::error_code ec;
        fs::create_directories(out, ec);
        if (ec)
            throw Error(ErrorKind::output,
                        fmt::format("{}: cannot create the run folder: {}", o_.out, ec.message()));
    }
}

std::int64_t Trainer::start_or_resume(LoopState& state) {
    std::int64_t step = 0;
    if (o_.resume) {
        step = load_checkpoint();
        if (rank0_) spdlog::info("resuming {} at step {}", o_.out, step);
    }
    const auto [resumed_loss, resumed_steps] = prepare_log(o_.resume ? step : -1);
    state.epoch_loss = resumed_loss;
    state.epoch_steps = resumed_steps;
    if (rank0_ && !o_.resume)
        io::write_file_atomic((fs::path(o_.out) / "train_config.json").string(),
                              train_options_json(o_).dump(2) + "\n");
    dist_->barrier();
    return step;
}

ProgressMode Trainer::progress_mode() const {
    const bool tty = isatty(2) != 0;
    ProgressMode m;
    m.bar =
        rank0_ && (o_.progress == "bar" || o_.progress == "on" || (o_.progress == "auto" && tty));
    m.lines = rank0_ && (o_.progress == "lines" || (o_.progress == "auto" && !tty));
    return m;
}

void Trainer::report_step(const ProgressMode& progress, LoopState& state, std::int64_t step,
                          std::int64_t epoch, double loss, std::int64_t shapes,
                          double step_seconds) {
    using clock = LoopState::clock;
    const double elapsed = std::chrono::duration<double>(clock::now() - state.t_start).count();
    const double rate = static_cast<double>(state.shapes_seen) / std::max(1e-9, elapsed);
    log_line({{"step", step},
              {"epoch", epoch + 1},
              {"loss", loss},
              {"lr", learning_rate(o_, step - 1, total_steps_, steps_per_epoch_)},
              {"shapes", shapes},
              {"step_s", step_seconds},
              {"shapes_per_s", rate}});
    const bool bar = progress.bar;
    const auto progress_due = clock::now() - state.t_bar >
                              (bar ? std::chrono::milliseconds(250) : std::chrono::seconds(10));
    if ((bar || progress.lines) && (progress_due || step == state.stop_at)) {
        state.t_bar = clock::now();
        const double eta = static_cast<double>(state.stop_at - step) * elapsed /
                           static_cast<double>(step - state.start_step);
        const std::string text =
            fmt::format("epoch {}/{} step {}/{} loss {:.4f} {:.1f} shapes/s ETA {}", epoch + 1,
                        o_.epochs, step, state.stop_at, loss, rate, format_duration(eta));
        if (bar)
            fmt::print(stderr, "\r\x1b[K{}", text);
        else
            spdlog::info("{}", text);
    }
}

nlohmann::json Trainer::val_by_source_json(const std::vector<MetricTotals>& by_source) const {
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t k = 0; k < by_source.size(); ++k)
        out.push_back({{"data", o_.data[k].path},
                       {"val_pa", by_source[k].pooled_pa()},
                       {"val_pa_per_shape", by_source[k].per_shape_pa()},
                       {"val_ca", by_source[k].ca()},
                       {"val_scd", by_source[k].mean_scd()},
                       {"val_shapes", by_source[k].shapes}});
    return out;
}

void Trainer::end_epoch(const ProgressMode& progress, LoopState& state, std::int64_t step,
                        TrainSummary& summary) {
    ++summary.epochs_done;
    const std::int64_t ep = step / steps_per_epoch_;
    const double epoch_loss = state.epoch_loss;
    const std::int64_t epoch_steps = state.epoch_steps;
    if (rank0_ && !val_.empty() && (ep % o_.val_every == 0 || step == total_steps_)) {
        std::vector<MetricTotals> by_source;
        const MetricTotals v = validate(step, &by_source);
        last_val_ = {{"step", step},
                     {"epoch", ep},
                     {"val_scd", v.mean_scd()},
                     {"val_pa", v.pooled_pa()},
                     {"val_ca", v.ca()}};
        summary.val_scd = v.mean_scd();
        summary.val_pa = v.pooled_pa();
        summary.val_ca = v.ca();
        log_line({{"step", step},
                  {"epoch", ep},
                  {"loss", epoch_loss / std::max<std::int64_t>(1, epoch_steps)},
                  {"val_scd", v.mean_scd()},
                  {"val_pa", v.pooled_pa()},
                  {"val_pa_per_shape", v.per_shape_pa()},
                  {"val_ca", v.ca()},
                  {"val_ca_sym", v.ca_sym()},
                  {"val_kind", o_.stage == "inprocess" ? "inprocess" : "assembly"},
                  {"val_shapes", v.shapes},
                  {"val_by_source", val_by_source_json(by_source)}});
        if (progress.bar) fmt::print(stderr, "\n");
        // With several data sets, each one's PA: " (data: PA 46.42%; corpus: PA 5.22%)".
        std::string per_source;
        for (std::size_t k = 0; by_source.size() > 1 && k < by_source.size(); ++k) {
            fs::path name = fs::path(o_.data[k].path).lexically_normal();
            if (name.filename().empty()) name = name.parent_path();  // "data/" -> "data"
            per_source +=
                fmt::format("{}{}: PA {:.2f}%{}", k == 0 ? " (" : "; ", name.filename().string(),
                            100 * by_source[k].pooled_pa(), k + 1 == by_source.size() ? ")" : "");
        }
        spdlog::info("epoch {}: loss {:.4f}, val{} SCD {:.5f} PA {:.2f}% CA {:.2f}%{}", ep,
                     epoch_loss / std::max<std::int64_t>(1, epoch_steps),
                     o_.stage == "inprocess" ? " (in-process)" : "", v.mean_scd(),
                     100 * v.pooled_pa(), 100 * v.ca(), per_source);
    }
    state.epoch_loss = 0.0;
    state.epoch_steps = 0;
}

bool Trainer::checkpoint_or_stop(LoopState& state, std::int64_t step, TrainSummary& summary) {
    using clock = LoopState::clock;
    // Every rank must agree on stopping (a signal may reach one rank only, and each rank reads
    // its own clock).
    const bool out_of_time =
        o_.max_minutes > 0 &&
        std::chrono::duration<double>(clock::now() - state.t_start).count() > 60.0 * o_.max_minutes;
    torch::Tensor stop = torch::full({1}, g_stop.load() || out_of_time ? 1.0f : 0.0f);
    std::vector<torch::Tensor> flag = {stop};
    dist_->all_reduce_sum(flag);
    const bool stopping = flag[0].item<float>() > 0;
    if (stopping ||
        clock::now() - state.t_ckpt > std::chrono::duration<double>(60.0 * o_.checkpoint_minutes)) {
        save_checkpoint(step);
        write_model(step);
        state.t_ckpt = clock::now();
    }
    if (stopping) {
        if (rank0_ && out_of_time && !g_stop.load())
            spdlog::info(
                "stopped at the time limit ({} min) at step {} (checkpoint written; "
                "--resume continues)",
                o_.max_minutes, step);
        else if (rank0_)
            spdlog::warn("stopped by a signal at step {} (checkpoint written; --resume continues)",
                         step);
        summary.stopped_early = true;
    }
    return stopping;
}

TrainSummary Trainer::run() {
    validate_train_options(o_);
    dist_ = DistributedContext::from_env();
    rank0_ = dist_->rank() == 0;
    prepare_run_folder();
    setup_device();
    build_model();
    load_data();

    LoopState state;
    std::int64_t step = start_or_resume(state);

    const ProgressMode progress = progress_mode();
    g_stop.store(false);
    const StopSignals stop_signals;

    TrainSummary summary;
    summary.start_step = step;
    summary.total_steps = total_steps_;
    summary.last_loss = logged_last_loss_;
    if (o_.stage != "inprocess") net_->train();
    if (decoder_) decoder_->train();
    using clock = LoopState::clock;
    state.t_start = clock::now();
    state.t_ckpt = clock::now(), state.t_bar = clock::now() - std::chrono::seconds(1);
    state.start_step = step;
    state.stop_at = o_.max_steps > 0 ? std::min(total_steps_, o_.max_steps) : total_steps_;
    while (step < state.stop_at) {
        const std::int64_t epoch = step / steps_per_epoch_, k = step % steps_per_epoch_;
        const auto t0 = clock::now();
        std::int64_t shapes = 0;
        const double loss = train_step(step, epoch, k, shapes);
        ++step;
        state.shapes_seen += shapes;
        state.epoch_loss += loss;
        ++state.epoch_steps;
        const double dt = std::chrono::duration<double>(clock::now() - t0).count();
        summary.last_loss = loss;
        report_step(progress, state, step, epoch, loss, shapes, dt);
        const bool epoch_end = step % steps_per_epoch_ == 0;
        if (epoch_end) end_epoch(progress, state, step, summary);
        if (checkpoint_or_stop(state, step, summary)) break;
    }
    if (progress.bar) fmt::print(stderr, "\n");
    save_checkpoint(step);
    write_model(step);
    dist_->barrier();
    summary.steps = step;
    summary.epochs = static_cast<double>(step) / static_cast<double>(steps_per_epoch_);
    summary.stopped_early = summary.stopped_early || step < total_steps_;
    if (!last_val_.is_null()) {
        summary.val_scd = last_val_.value("val_scd", -1.0);
        summary.val_pa = last_val_.value("val_pa", -1.0);
        summary.val_ca = last_val_.value("val_ca", -1.0);
    }
    return summary;
}

}  // namespace

TrainSummary train(const TrainOptions& options) {
    Trainer t(options);
    return t.run();
}

}  // namespace partasm::model
