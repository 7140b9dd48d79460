// Model files of libtorch networks: writing and loading model.json + model.safetensors
// (docs/model.md "Model files"); the torch-free reader is model/engine/model_file.h.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "io/safetensors.h"
#include "model/engine/model_config.h"
#include "model/train/networks.h"

namespace partasm::model {

/// Every parameter and buffer of `module` as F32 tensors named "<prefix><dotted name>".
void append_module_tensors(torch::nn::Module& module, const std::string& prefix,
                           io::SafetensorsFile& out);
/// Loads the tensors named "<prefix>..." into `module`; every parameter/buffer must be present with
/// the same shape and dtype, and no other "<prefix>" tensor may exist. Throws Error(format)
/// "<what>: tensor '<name>': ..." otherwise.
void load_module_tensors(torch::nn::Module& module, const io::SafetensorsFile& file,
                         const std::string& prefix, const std::string& what);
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
/// Error(format) for anything that does not fit.
LoadedModel load_model(const std::string& path);

}  // namespace partasm::model
