// Reading a model file (model.json + model.safetensors, docs/model.md) without libtorch: the
// checks every loader shares (format tag and version, architecture, weights' SHA-256, safetensors
// layout). The libtorch loader (model/train/network_file.h load_model) and the inference engine
// (model/engine/engine.h) both start here.
#pragma once

#include <filesystem>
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

/// The weights file a model.json names ("weights", default `default_name`; it must lie next to
/// model.json), checked against "weights_sha256" when given, and decoded. Shared by the network
/// loader above and the template library (model/engine/template_library.h). Throws Error(input)
/// when unreadable, Error(format) "<file>: <problem>"; `weights_path` (optional) receives its
/// path. A "weights" or "weights_sha256" that is not a string throws nlohmann's type_error.
io::SafetensorsFile read_weights_file(const std::filesystem::path& json_path,
                                      const nlohmann::json& info, const std::string& default_name,
                                      std::string* weights_path = nullptr);

}  // namespace partasm::model
