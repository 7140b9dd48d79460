// ModelConfig to and from model.json, with every value checked.
#include "model/engine/model_config.h"

#include <fmt/format.h>

#include "io/error.h"

namespace partasm::model {

EncodingMode parse_encoding_mode(const std::string& text) {
    if (text == "none") return EncodingMode::none;
    if (text == "inter") return EncodingMode::inter;
    if (text == "intra") return EncodingMode::intra;
    if (text == "both") return EncodingMode::both;
    throw Error(ErrorKind::usage,
                fmt::format("encoding '{}': expected none, inter, intra or both", text));
}

const char* to_string(EncodingMode mode) {
    switch (mode) {
        case EncodingMode::none: return "none";
        case EncodingMode::inter: return "inter";
        case EncodingMode::intra: return "intra";
        case EncodingMode::both: return "both";
    }
    return "?";
}

Architecture parse_architecture(const std::string& text) {
    if (text == "transformer") return Architecture::transformer;
    if (text == "global") return Architecture::global;
    throw Error(ErrorKind::usage,
                fmt::format("architecture '{}': expected transformer or global", text));
}

const char* to_string(Architecture arch) {
    return arch == Architecture::transformer ? "transformer" : "global";
}

int ModelConfig::encoding_dim() const {
    switch (encoding) {
        case EncodingMode::none: return 0;
        case EncodingMode::inter:
        case EncodingMode::intra: return max_parts;
        case EncodingMode::both: return 2 * max_parts;
    }
    return 0;
}

void ModelConfig::validate() const {
    auto need = [](bool ok, const char* field, const std::string& what) {
        if (!ok) throw Error(ErrorKind::usage, fmt::format("{}: {}", field, what));
    };
    need(layers >= 1 && layers <= 64, "layers", "must be in [1, 64]");
    need(d_model >= 8 && d_model <= 4096, "d_model", "must be in [8, 4096]");
    need(heads >= 1 && d_model % heads == 0, "heads",
         fmt::format("must divide d_model ({})", d_model));
    // Upper bounds keep a hostile model.json from asking for unbounded work or memory before
    // anything is allocated (docs/model.md "Model files"; issue 19): each is far above any
    // trained model's (the paper's: 6 layers, d_model 256, ff 512, 1000 points, noise 64).
    need(ff_dim >= 1 && ff_dim <= kMaxFfDim, "ff_dim",
         fmt::format("must be in [1, {}]", kMaxFfDim));
    need(points >= 1 && points <= kMaxPoints, "points",
         fmt::format("must be in [1, {}]", kMaxPoints));
    need(noise_dim >= 0 && noise_dim <= kMaxNoiseDim, "noise_dim",
         fmt::format("must be in [0, {}]", kMaxNoiseDim));
    need(max_parts >= 2 && max_parts <= 256, "max_parts", "must be in [2, 256]");
    need(decoder_layers >= 1 && decoder_layers <= 64, "decoder_layers", "must be in [1, 64]");
    need(dropout >= 0.0 && dropout < 1.0, "dropout", "must be in [0, 1)");
    need(part_order == "size" || part_order == "dataset", "part_order", "must be size or dataset");
}

nlohmann::json to_json(const ModelConfig& c) {
    return {{"architecture", to_string(c.architecture)},
            {"layers", c.layers},
            {"d_model", c.d_model},
            {"heads", c.heads},
            {"ff_dim", c.ff_dim},
            {"points", c.points},
            {"noise_dim", c.noise_dim},
            {"max_parts", c.max_parts},
            {"encoding", to_string(c.encoding)},
            {"decoder_layers", c.decoder_layers},
            {"dropout", c.dropout},
            {"part_order", c.part_order}};
}

ModelConfig model_config_from_json(const nlohmann::json& j) {
    if (!j.is_object()) throw Error(ErrorKind::format, "model config: not a JSON object");
    ModelConfig c;
    c.part_order =
        "dataset";  // files from before part_order existed were trained in data-set order
    for (auto item = j.begin(); item != j.end(); ++item) {
        // Named copies, not structured bindings: lambdas below capture them (clang 14).
        const std::string key = item.key();
        const nlohmann::json& v = item.value();
        auto get_int = [&](int& out) {
            if (!v.is_number_integer())
                throw Error(ErrorKind::format,
                            fmt::format("model config: '{}' must be an integer", key));
            out = v.get<int>();
        };
        auto get_str = [&]() {
            if (!v.is_string())
                throw Error(ErrorKind::format,
                            fmt::format("model config: '{}' must be a string", key));
            return v.get<std::string>();
        };
        try {
            if (key == "architecture")
                c.architecture = parse_architecture(get_str());
            else if (key == "layers")
                get_int(c.layers);
            else if (key == "d_model")
                get_int(c.d_model);
            else if (key == "heads")
                get_int(c.heads);
            else if (key == "ff_dim")
                get_int(c.ff_dim);
            else if (key == "points")
                get_int(c.points);
            else if (key == "noise_dim")
                get_int(c.noise_dim);
            else if (key == "max_parts")
                get_int(c.max_parts);
            else if (key == "encoding")
                c.encoding = parse_encoding_mode(get_str());
            else if (key == "decoder_layers")
                get_int(c.decoder_layers);
            else if (key == "part_order")
                c.part_order = get_str();
            else if (key == "dropout") {
                if (!v.is_number())
                    throw Error(ErrorKind::format, "model config: 'dropout' must be a number");
                c.dropout = v.get<double>();
            } else {
                throw Error(ErrorKind::format, fmt::format("model config: unknown key '{}'", key));
            }
        } catch (const Error& e) {
            throw Error(ErrorKind::format, e.what());
        }
    }
    try {
        c.validate();
    } catch (const Error& e) {
        throw Error(ErrorKind::format, std::string("model config: ") + e.what());
    }
    return c;
}

}  // namespace partasm::model
