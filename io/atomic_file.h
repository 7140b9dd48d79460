// Writing files so that readers never see a partial one: temporary file in the same folder,
// flushed, then renamed over the target.
#pragma once

#include <string>
#include <string_view>

namespace partasm::io {

/// Writes bytes to path atomically. Throws Error(output) naming the path on failure, and leaves
/// neither the target nor a temporary file behind.
void write_file_atomic(const std::string& path, std::string_view bytes);

/// Reads a whole file. Throws Error(input) "<path>: cannot open" / "<path>: is a directory".
std::string read_file(const std::string& path);

}  // namespace partasm::io
