// Reading a model file (model.json + model.safetensors, docs/model.md) without libtorch: the
// checks every loader shares (format tag and version, architecture, weights' SHA-256, safetensors
// layout). The libtorch loader (model/train/network_file.h load_model) and the inference engine
// (model/engine/engine.h) both start here.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "io/safetensors.h"
#include "model/engine/model_config.h"

namespace partasm::model {

struct ModelFileContents {
    ModelConfig config;
    nlohmann::json info;          ///< the whole model.json
    io::SafetensorsFile tensors;  ///< every tensor of model.safetensors
    std::string json_path;        ///< the model.json read
    std::string weights_path;     ///< the safetensors file read (names it in tensor errors)
    bool inprocess = false;       ///< stage "inprocess": "decoder." tensors are present
};

/// Reads a run folder (model.json inside) or a model.json path. Throws Error(input) for a
/// missing/unreadable file, Error(format) "<file>: <problem>" for anything that does not fit
/// (both exit 2: a model file is an input).
/// Tensor names and shapes are checked by the loaders.
ModelFileContents read_model_file(const std::string& path);

}  // namespace partasm::model
