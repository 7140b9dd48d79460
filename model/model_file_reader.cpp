// read_model_file (model/model_file.h): the torch-free half of loading a model file.
#include <fmt/format.h>

#include <filesystem>

#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/error.h"
#include "model/model_file.h"

namespace partasm::model {
namespace fs = std::filesystem;

ModelFileContents read_model_file(const std::string& path) {
    fs::path json_path = path;
    if (fs::is_directory(json_path)) json_path /= "model.json";
    const std::string what = json_path.string();
    const std::string text = io::read_file(what);
    ModelFileContents out;
    out.json_path = what;
    out.info = nlohmann::json::parse(text, nullptr, false);
    if (out.info.is_discarded() || !out.info.is_object())
        throw Error(ErrorKind::model, fmt::format("{}: not a JSON object", what));
    if (out.info.value("format", "") != "partasm-model")
        throw Error(ErrorKind::model, fmt::format("{}: not a partasm model file (format tag)", what));
    if (out.info.value("format_version", 0) != 1)
        throw Error(ErrorKind::model, fmt::format("{}: format_version {} is not supported (expected {})", what,
                                                  out.info.value("format_version", 0), 1));
    if (!out.info.contains("architecture")) throw Error(ErrorKind::model, fmt::format("{}: no architecture", what));
    try {
        out.config = model_config_from_json(out.info["architecture"]);
    } catch (const Error& e) {
        throw Error(ErrorKind::model, fmt::format("{}: {}", what, e.what()));
    }
    const std::string weights_name = out.info.value("weights", "model.safetensors");
    if (weights_name.find('/') != std::string::npos || weights_name.find('\\') != std::string::npos)
        throw Error(ErrorKind::model, fmt::format("{}: weights '{}' must be a file next to it", what, weights_name));
    out.weights_path = (json_path.parent_path() / weights_name).string();
    const std::string bytes = io::read_file(out.weights_path);
    const std::string sha = out.info.value("weights_sha256", "");
    if (!sha.empty() && sha != io::sha256_hex(bytes))
        throw Error(ErrorKind::model,
                    fmt::format("{}: SHA-256 does not match model.json (corrupt or replaced)", out.weights_path));
    try {
        out.tensors = io::decode_safetensors(bytes, out.weights_path);
    } catch (const Error& e) {
        throw Error(ErrorKind::model, e.what());
    }
    out.inprocess = out.info.value("stage", "assembly") == "inprocess";
    return out;
}

}  // namespace partasm::model
