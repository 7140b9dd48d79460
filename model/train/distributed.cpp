// Distributed data-parallel training over c10d's Gloo process group (Debian's libtorch is built
// with USE_C10D_GLOO; its headers need libgloo-dev).
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#if PARTASM_HAVE_GLOO
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#endif

#include <chrono>
#include <cstdlib>

#include "io/error.h"
#include "model/train/distributed.h"
#include "model/train/train.h"

namespace partasm::model {

struct DistributedContext::Impl {
#if PARTASM_HAVE_GLOO
    c10::intrusive_ptr<c10d::Store> store;
    c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
#endif
};

namespace {

std::string env_or(const char* name, const std::string& fallback) {
    const char* v = std::getenv(name);
    return v && *v ? std::string(v) : fallback;
}

int env_int(const char* name, int fallback, int lo, int hi) {
    const std::string text = env_or(name, "");
    if (text.empty()) return fallback;
    try {
        std::size_t used = 0;
        const long v = std::stol(text, &used);
        if (used != text.size() || v < lo || v > hi) throw std::out_of_range(name);
        return static_cast<int>(v);
    } catch (const std::exception&) {
        throw Error(ErrorKind::usage,
                    fmt::format("environment {}='{}': expected an integer in [{}, {}]", name, text,
                                lo, hi));
    }
}

}  // namespace

DistributedContext::~DistributedContext() = default;

bool distributed_available() {
#if PARTASM_HAVE_GLOO
    return true;
#else
    return false;
#endif
}

std::unique_ptr<DistributedContext> DistributedContext::from_env() {
    std::unique_ptr<DistributedContext> ctx(new DistributedContext());
    ctx->world_ = env_int("WORLD_SIZE", 1, 1, 65536);
    if (ctx->world_ == 1) return ctx;
    ctx->rank_ = env_int("RANK", -1, 0, ctx->world_ - 1);
    if (ctx->rank_ < 0) throw Error(ErrorKind::usage, "environment: WORLD_SIZE > 1 needs RANK");
#if !PARTASM_HAVE_GLOO
    throw Error(ErrorKind::usage,
                fmt::format("WORLD_SIZE={}: this partasm was built without gloo (libgloo-dev), "
                            "so distributed training is unavailable",
                            ctx->world_));
#else
    const std::string addr = env_or("MASTER_ADDR", "127.0.0.1");
    const int port = env_int("MASTER_PORT", 29500, 1, 65535);
    try {
        c10d::TCPStoreOptions opts;
        opts.port = static_cast<std::uint16_t>(port);
        opts.isServer = ctx->rank_ == 0;
        opts.numWorkers = static_cast<std::size_t>(ctx->world_);
        opts.waitWorkers = true;
        opts.timeout = std::chrono::seconds(env_int("PARTASM_DIST_TIMEOUT_S", 300, 1, 86400));
        ctx->impl_ = std::make_unique<Impl>();
        ctx->impl_->store = c10::make_intrusive<c10d::TCPStore>(addr, opts);
        auto options = c10d::ProcessGroupGloo::Options::create();
        options->timeout = opts.timeout;
        // GLOO_SOCKET_IFNAME picks the interface as in PyTorch; otherwise the one that reaches
        // MASTER_ADDR's host name resolution (loopback for 127.0.0.1).
        const std::string ifname = env_or("GLOO_SOCKET_IFNAME", "");
        options->devices.push_back(ifname.empty()
                                       ? c10d::ProcessGroupGloo::createDeviceForHostname(addr)
                                       : c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
        ctx->impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(
            ctx->impl_->store, ctx->rank_, ctx->world_, options);
    } catch (const c10::Error& e) {
        throw Error(ErrorKind::input,
                    fmt::format("distributed rendezvous at {}:{} (rank {} of {}): {}", addr, port,
                                ctx->rank_, ctx->world_, e.what_without_backtrace()));
    } catch (const std::exception& e) {
        throw Error(ErrorKind::input,
                    fmt::format("distributed rendezvous at {}:{} (rank {} of {}): {}", addr, port,
                                ctx->rank_, ctx->world_, e.what()));
    }
    spdlog::info("distributed: rank {} of {} via {}:{} (gloo)", ctx->rank_, ctx->world_, addr,
                 port);
    return ctx;
#endif
}

#if PARTASM_HAVE_GLOO
namespace {

// Gloo works on contiguous CPU tensors: flatten everything into one buffer (one collective per
// call instead of one per parameter), then copy back.
torch::Tensor flatten_cpu(const std::vector<torch::Tensor>& tensors) {
    std::vector<torch::Tensor> flat;
    for (const torch::Tensor& t : tensors)
        flat.push_back(t.detach().to(torch::kCPU, torch::kFloat32).reshape({-1}));
    return torch::cat(flat);
}

void unflatten_into(const torch::Tensor& buffer, std::vector<torch::Tensor>& tensors) {
    torch::NoGradGuard no_grad;
    std::int64_t offset = 0;
    for (torch::Tensor& t : tensors) {
        const std::int64_t n = t.numel();
        t.copy_(buffer.narrow(0, offset, n).view(t.sizes()).to(t.device(), t.scalar_type()));
        offset += n;
    }
}

}  // namespace
#endif

void DistributedContext::all_reduce_sum(std::vector<torch::Tensor>& tensors) {
    if (world_ == 1 || tensors.empty()) return;
#if PARTASM_HAVE_GLOO
    std::vector<at::Tensor> buf = {flatten_cpu(tensors)};
    impl_->group->allreduce(buf)->wait();
    unflatten_into(buf[0], tensors);
#endif
}

void DistributedContext::broadcast_from_root(std::vector<torch::Tensor>& tensors) {
    if (world_ == 1 || tensors.empty()) return;
#if PARTASM_HAVE_GLOO
    std::vector<at::Tensor> buf = {flatten_cpu(tensors)};
    impl_->group->broadcast(buf)->wait();
    unflatten_into(buf[0], tensors);
#endif
}

void DistributedContext::barrier() {
    if (world_ == 1) return;
#if PARTASM_HAVE_GLOO
    impl_->group->barrier()->wait();
#endif
}

}  // namespace partasm::model
