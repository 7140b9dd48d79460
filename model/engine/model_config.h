// The architecture of an assembly network, as stored in a model file's config (docs/model.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace partasm::model {

/// Which parts of the instance encoding (paper Algorithm 1) are attached to every attention
/// layer's input.
enum class EncodingMode {
    none,   ///< no instance encoding
    inter,  ///< one-hot of the part's slot over max_parts
    intra,  ///< one-hot of the part's equivalence class over max_parts
    both,   ///< inter and intra concatenated (the paper's model)
};
/// "none" / "inter" / "intra" / "both"; parse throws Error(usage) otherwise.
EncodingMode parse_encoding_mode(const std::string& text);
const char* to_string(EncodingMode mode);

/// Which network.
enum class Architecture {
    transformer,  ///< the instance-encoded transformer (paper III-A)
    global,       ///< B-Global: PointNet global feature concatenated to each part's, MLP
};
Architecture parse_architecture(const std::string& text);
const char* to_string(Architecture arch);

/// Upper bounds of the sizes a config may ask for (ModelConfig::validate), besides layers and
/// decoder_layers <= 64, d_model <= 4096 and max_parts <= 256.
inline constexpr int kMaxFfDim = 16384;
inline constexpr int kMaxPoints =
    8192;  ///< points per part the network reads (sampled per kit part)
inline constexpr int kMaxNoiseDim = 1024;

/// Network hyper-parameters. Defaults follow the paper (III-A, IV-B).
struct ModelConfig {
    Architecture architecture = Architecture::transformer;
    int layers = 6;      ///< encoder layers; each one predicts poses (intermediate supervision)
    int d_model = 256;   ///< part feature / attention width
    int heads = 8;       ///< attention heads (d_model must be divisible)
    int ff_dim = 512;    ///< feed-forward width inside each attention layer
    int points = 1000;   ///< points per part the network sees (first `points` of each cloud)
    int noise_dim = 64;  ///< per-part Gaussian noise for Min-of-N; 0 disables
    int max_parts = 20;  ///< N_max: slots of the inter-class one-hot, most parts per shape
    EncodingMode encoding = EncodingMode::both;
    int decoder_layers = 6;  ///< in-process decoder layers (paper IV-F)
    double dropout = 0.0;    ///< attention/FFN dropout
    /// The order the network sees the parts in (model/engine/part_order.h): "size" (sorted by
    /// canonical size; independent of the input order) or "dataset" (the records' own order: model
    /// files written before this field existed read as "dataset").
    std::string part_order = "size";

    /// Encoding width: 0, max_parts or 2 * max_parts.
    int encoding_dim() const;
    /// Throws Error(usage) naming the field for an out-of-range value.
    void validate() const;
};

nlohmann::json to_json(const ModelConfig& config);
/// Reads the fields of to_json(); a missing key keeps its default, an unknown key or a wrong
/// type throws Error(format).
ModelConfig model_config_from_json(const nlohmann::json& j);

}  // namespace partasm::model
