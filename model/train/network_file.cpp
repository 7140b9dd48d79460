// Model files: weights in safetensors (data only, no pickle) + model.json (docs/model.md).
#include <fmt/format.h>

#include <cstring>
#include <filesystem>

#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/error.h"
#include "io/sha256.h"
#include "io/version.h"
#include "model/engine/model_file.h"
#include "model/train/network_file.h"
#include "model/train/networks.h"

namespace partasm::model {
namespace fs = std::filesystem;

namespace {
constexpr const char* kFormatTag = "partasm-model";
constexpr int kFormatVersion = 1;

std::vector<std::pair<std::string, torch::Tensor>> module_entries(torch::nn::Module& module) {
    std::vector<std::pair<std::string, torch::Tensor>> out;
    for (const auto& p : module.named_parameters(true)) out.emplace_back(p.key(), p.value());
    for (const auto& b : module.named_buffers(true)) out.emplace_back(b.key(), b.value());
    return out;
}
}  // namespace

io::NamedTensor named_from_tensor(const std::string& name, const torch::Tensor& t) {
    const torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    io::NamedTensor n;
    n.name = name;
    n.dtype = io::TensorDType::f32;
    n.shape.assign(c.sizes().begin(), c.sizes().end());
    n.bytes.assign(reinterpret_cast<const char*>(c.data_ptr<float>()),
                   static_cast<std::size_t>(c.numel()) * 4);
    return n;
}

torch::Tensor tensor_from_named(const io::NamedTensor& n) {
    if (n.dtype != io::TensorDType::f32)
        throw Error(ErrorKind::format, fmt::format("tensor '{}': dtype {}, expected F32", n.name,
                                                  io::to_string(n.dtype)));
    torch::Tensor t = torch::empty(n.shape, torch::kFloat32);
    if (static_cast<std::size_t>(t.numel()) * 4 != n.bytes.size())
        throw Error(ErrorKind::format,
                    fmt::format("tensor '{}': byte size does not match its shape", n.name));
    if (!n.bytes.empty()) std::memcpy(t.data_ptr<float>(), n.bytes.data(), n.bytes.size());
    return t;
}

void append_module_tensors(torch::nn::Module& module, const std::string& prefix,
                           io::SafetensorsFile& out) {
    for (const auto& [name, t] : module_entries(module))
        out.tensors.push_back(named_from_tensor(prefix + name, t));
}

void load_module_tensors(torch::nn::Module& module, const io::SafetensorsFile& file,
                         const std::string& prefix, const std::string& what) {
    torch::NoGradGuard no_grad;
    auto entries = module_entries(module);
    std::size_t expected = 0;
    for (auto& [name, t] : entries) {
        const std::string full = prefix + name;
        const io::NamedTensor* n = file.find(full);
        if (!n)
            throw Error(ErrorKind::format, fmt::format("{}: tensor '{}' is missing", what, full));
        std::vector<std::int64_t> want(t.sizes().begin(), t.sizes().end());
        if (n->shape != want)
            throw Error(ErrorKind::format,
                        fmt::format("{}: tensor '{}' has shape [{}], the model needs [{}]", what,
                                    full, fmt::join(n->shape, ", "), fmt::join(want, ", ")));
        torch::Tensor v = with_context(what, [&] { return tensor_from_named(*n); });
        if (!torch::isfinite(v).all().item<bool>())
            throw Error(ErrorKind::format,
                        fmt::format("{}: tensor '{}' holds NaN or infinity", what, full));
        t.copy_(v.to(t.device(), t.scalar_type()));
        ++expected;
    }
    std::size_t present = 0;
    for (const io::NamedTensor& n : file.tensors)
        if (n.name.rfind(prefix, 0) == 0) ++present;
    if (present != expected) {
        for (const io::NamedTensor& n : file.tensors) {
            if (n.name.rfind(prefix, 0) != 0) continue;
            bool known = false;
            for (auto& e : entries) known = known || prefix + e.first == n.name;
            if (!known)
                throw Error(ErrorKind::format,
                            fmt::format("{}: unexpected tensor '{}'", what, n.name));
        }
    }
}

void write_model_files(const std::string& dir, AssemblyNetImpl& net, InprocessDecoderImpl* decoder,
                       const nlohmann::json& extra) {
    io::SafetensorsFile file;
    append_module_tensors(net, "net.", file);
    if (decoder) append_module_tensors(*decoder, "decoder.", file);
    file.metadata["format"] = kFormatTag;
    const std::string bytes = io::encode_safetensors(file);
    const std::string weights = (fs::path(dir) / "model.safetensors").string();
    io::write_file_atomic(weights, bytes);

    nlohmann::json j = extra;
    j["format"] = kFormatTag;
    j["format_version"] = kFormatVersion;
    j["partasm_version"] = version_string();
    j["git_hash"] = git_hash();
    // An in-process run keeps the encoder's config but builds its own decoder: its layer count
    // is the decoder's (the encoder's config may carry another decoder_layers).
    ModelConfig arch = net.config;
    if (decoder) arch.decoder_layers = decoder->config.decoder_layers;
    j["architecture"] = to_json(arch);
    j["stage"] = decoder ? "inprocess" : "assembly";
    j["weights"] = "model.safetensors";
    j["weights_sha256"] = io::sha256_hex(bytes);
    // What a user needs to feed the network and read its output (REFERENCE.md).
    j["conventions"] = {
        {"pose",
         "[tx, ty, tz, qw, qx, qy, qz], part canonical frame -> normalised object space, x = R(q) "
         "c + t"},
        {"translation", "tanh, in (-1, 1) normalised units"},
        {"rotation", "unit quaternion: raw output + [1, 0, 0, 0], then normalised"},
        {"normalisation", "x_norm = (x_object - centre) / scale; scale = largest part box extent"},
        {"points_per_part", net.config.points},
        {"max_parts", net.config.max_parts},
        {"distances", "squared Euclidean; PA threshold 0.01, CA threshold 0.01"}};
    io::write_file_atomic((fs::path(dir) / "model.json").string(), j.dump(2) + "\n");
}

LoadedModel load_model(const std::string& path) {
    ModelFileContents contents = read_model_file(path);
    LoadedModel out;
    out.config = contents.config;
    out.info = std::move(contents.info);
    const io::SafetensorsFile& file = contents.tensors;
    const std::string& weights = contents.weights_path;
    torch::manual_seed(0);
    out.net = make_network(out.config);
    load_module_tensors(*out.net, file, "net.", weights);
    if (out.info.value("stage", "assembly") == "inprocess") {
        out.decoder = InprocessDecoder(out.config);
        load_module_tensors(*out.decoder, file, "decoder.", weights);
    } else {
        for (const io::NamedTensor& n : file.tensors)
            if (n.name.rfind("net.", 0) != 0)
                throw Error(ErrorKind::format,
                            fmt::format("{}: unexpected tensor '{}'", weights, n.name));
    }
    out.net->eval();
    return out;
}

}  // namespace partasm::model
