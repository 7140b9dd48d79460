// libFuzzer target for the model-file loader's parsers: the safetensors decoder and the
// model.json architecture reader. Any input must give a result or a partasm::Error, never a
// crash, hang, huge allocation or out-of-bounds read (ASan + UBSan). Build and run:
//   bash scripts/fuzz-safetensors.sh [seconds]      (corpus: tests/fuzz/corpus/safetensors)
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "io/error.h"
#include "io/safetensors.h"
#include "model/engine/model_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    try {
        const partasm::io::SafetensorsFile f = partasm::io::decode_safetensors(bytes, "fuzz");
        // What decodes must re-encode to bytes that decode to the same tensors.
        const std::string again = partasm::io::encode_safetensors(f);
        const partasm::io::SafetensorsFile g = partasm::io::decode_safetensors(again, "fuzz");
        if (g.tensors.size() != f.tensors.size()) __builtin_trap();
    } catch (const partasm::Error&) {
    }
    // The same bytes as a model.json architecture object.
    const nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end(), nullptr, false);
    if (!j.is_discarded()) {
        try {
            (void)partasm::model::model_config_from_json(
                j.is_object() && j.contains("architecture") ? j["architecture"] : j);
        } catch (const partasm::Error&) {
        }
    }
    return 0;
}
