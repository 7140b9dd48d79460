// The `--key value` command line shared by the hand-written benchmarks (inference_bench,
// train_bench): integer options with defaults, a few string options, and the network size
// they describe.
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "model/engine/model_config.h"

namespace partasm::bench {

/// Reads `--key value` pairs into `ints` (keys must be present there already; values by atoi)
/// or `strings` (likewise). Prints "unknown option X" and returns false on any other key.
inline bool parse_bench_args(int argc, char** argv, std::map<std::string, int>& ints,
                             std::map<std::string, std::string>* strings = nullptr) {
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = std::string(argv[i]).substr(2);
        if (strings && strings->count(k)) {
            (*strings)[k] = argv[i + 1];
        } else if (ints.count(k)) {
            ints[k] = std::atoi(argv[i + 1]);
        } else {
            std::fprintf(stderr, "unknown option %s\n", argv[i]);
            return false;
        }
    }
    return true;
}

/// The network size of the options layers, d-model, heads, ff-dim, points, noise-dim.
inline model::ModelConfig bench_model_config(const std::map<std::string, int>& a, int max_parts) {
    return {.layers = a.at("layers"),
            .d_model = a.at("d-model"),
            .heads = a.at("heads"),
            .ff_dim = a.at("ff-dim"),
            .points = a.at("points"),
            .noise_dim = a.at("noise-dim"),
            .max_parts = max_parts};
}

}  // namespace partasm::bench
