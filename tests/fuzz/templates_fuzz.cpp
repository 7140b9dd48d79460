// libFuzzer target for the template library reader (model/engine/template_library.h): the input
// is a model.json text and a templates.safetensors file, separated by the first NUL byte. Any
// input must give a library or a partasm::Error, never a crash, hang, huge allocation or
// out-of-bounds read (ASan + UBSan); a library that loads must also match a kit. Seeds:
// tests/fuzz/corpus/templates_fuzz (bash scripts/fuzz.sh 600 templates_fuzz).
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "io/error.h"
#include "io/safetensors.h"
#include "model/engine/template_library.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    const std::size_t nul = bytes.find('\0');
    const std::string_view json = bytes.substr(0, nul);
    const std::string_view weights = nul == std::string_view::npos ? "" : bytes.substr(nul + 1);
    const nlohmann::json info = nlohmann::json::parse(json.begin(), json.end(), nullptr, false);
    if (info.is_discarded()) return 0;
    try {
        const partasm::model::TemplateLibrary lib = partasm::model::TemplateLibrary::parse(
            info, partasm::io::decode_safetensors(weights, "fuzz.safetensors"), "fuzz.json",
            "fuzz.safetensors");
        // Match a small kit made of the first template's own parts (at most 8 of them).
        std::vector<partasm::model::PartDescriptor> kit = lib.templates().at(0).parts;
        if (kit.size() > 8) kit.resize(8);
        const auto best = lib.best(kit, 2);
        if (best.empty()) __builtin_trap();
        (void)lib.poses(kit, best[0]);
        // With a real size and the first template left out (a leave-one-out evaluation), where
        // the library's "dataset" sources, as fuzzed as the rest, say which data set it is from.
        std::string sha;
        if (const auto d = info.find("dataset"); d != info.end() && d->is_object()) {
            const auto src = d->find("sources");
            if (src != d->end() && src->is_array() && !src->empty() && src->front().is_object()) {
                const auto m = src->front().find("manifest_sha256");
                if (m != src->front().end() && m->is_string()) sha = m->get<std::string>();
            }
        }
        (void)lib.holds_dataset(sha);
        const auto own = lib.template_of(lib.templates().at(0).id, sha);
        if (own && *own >= lib.templates().size()) __builtin_trap();
        const auto others = lib.best(kit, 2, "", own, 1.5);
        if (!others.empty()) (void)lib.poses(kit, others[0]);
    } catch (const partasm::Error&) {
    }
    return 0;
}
