// SHA-256 digests (OpenSSL) of bytes and files: the checksums of dataset shards and model weights.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace partasm::io {

/// SHA-256 of the bytes, lower-case hex (64 characters).
std::string sha256_hex(std::string_view bytes);
/// SHA-256 of the concatenated contents of the files, in order. Throws Error(input).
std::string sha256_files(const std::vector<std::string>& paths);

}  // namespace partasm::io
