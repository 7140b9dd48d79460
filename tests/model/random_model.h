// A randomly initialised model file for the engine and part-order tests (includes torch).
#pragma once

#include <filesystem>

#include "model/train/network_file.h"
#include "model/train/networks.h"

namespace partasm::test {

/// Writes a model of config `c` (with an in-process decoder when `inprocess`) to `dir`, weights
/// from seed `seed` scaled up so that every layer matters.
inline void write_random_model(const std::filesystem::path& dir, const model::ModelConfig& c,
                               bool inprocess, std::uint64_t seed) {
    std::filesystem::create_directories(dir);
    torch::manual_seed(static_cast<std::int64_t>(seed));
    auto net = model::make_network(c);
    model::InprocessDecoder dec{nullptr};
    if (inprocess) dec = model::InprocessDecoder(c);
    {
        torch::NoGradGuard g;
        for (auto& p : net->parameters()) p.mul_(2.0f).add_(0.05f * torch::randn_like(p));
        if (inprocess)
            for (auto& p : dec->parameters()) p.mul_(2.0f).add_(0.05f * torch::randn_like(p));
    }
    model::write_model_files(dir.string(), *net, inprocess ? dec.get() : nullptr, {});
}

}  // namespace partasm::test
