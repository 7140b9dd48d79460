// What the libFuzzer targets of tests/fuzz share: a per-process scratch file for the readers that
// take a path, and the one rule every target checks: any input gives a result or a
// partasm::Error, never another exception, a crash, a hang, a huge allocation or an
// out-of-bounds access (the targets run under ASan + UBSan; scripts/fuzz.sh).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "io/error.h"

namespace partasm::fuzz {

/// The input as bytes.
inline std::string_view bytes_of(const std::uint8_t* data, std::size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

/// Writes the input to a file of this process under the temp folder, with `extension` (".h5",
/// ".gltf"), and returns its path; the same path every call.
inline std::string scratch_file(std::string_view bytes, const std::string& extension) {
    const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                    ("partasm-fuzz-" + std::to_string(::getpid()) + extension);
    std::ofstream(p, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p.string();
}

/// Runs f(); a partasm::Error is an accepted outcome, anything else escapes to libFuzzer (which
/// reports an uncaught exception as a crash).
template <class F>
void expect_result_or_error(F&& f) {
    try {
        f();
    } catch (const partasm::Error&) {
    }
}

}  // namespace partasm::fuzz
