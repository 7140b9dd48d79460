// safetensors: a documented tensor file format that holds only data (no code, no pickle).
//
// Layout (https://github.com/huggingface/safetensors, "Format"):
//   8 bytes   N, unsigned little-endian 64-bit: size of the header
//   N bytes   UTF-8 JSON object: {"<name>": {"dtype": "F32", "shape": [2, 3],
//             "data_offsets": [begin, end]}, ..., "__metadata__": {"key": "value"}}
//   rest      the byte buffer; offsets are relative to its start, little-endian, row-major,
//             and the tensors cover it exactly (no holes, no overlaps).
// The parser checks every one of these rules and throws Error(format) naming the file and the
// tensor; it never reads outside the buffer (fuzzed by tests/fuzz/safetensors_fuzz.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace partasm::io {

enum class TensorDType { f64, f32, f16, bf16, i64, i32, i16, i8, u8, boolean };

/// "F32", "I64", ... as spelled in safetensors headers.
const char* to_string(TensorDType dtype);
/// Bytes per element.
std::size_t dtype_size(TensorDType dtype);

/// One named tensor: little-endian row-major bytes.
struct NamedTensor {
    std::string name;
    TensorDType dtype = TensorDType::f32;
    std::vector<std::int64_t> shape;  ///< empty for a scalar
    std::string bytes;                ///< product(shape) * dtype_size(dtype) bytes

    std::int64_t numel() const;
};

struct SafetensorsFile {
    std::vector<NamedTensor> tensors;             ///< sorted by name
    std::map<std::string, std::string> metadata;  ///< "__metadata__"
    const NamedTensor* find(const std::string& name) const;
};

/// Serialises tensors (sorted by name, header padded with spaces to a multiple of 8 bytes) and
/// metadata. Throws Error(format) for duplicate names or a byte size that does not match the
/// shape.
std::string encode_safetensors(const SafetensorsFile& file);

/// Parses bytes produced by any conforming writer. `what` names the source in errors.
/// Throws Error(format) "<what>: <rule broken>".
SafetensorsFile decode_safetensors(std::string_view bytes, const std::string& what = "safetensors");

/// encode_safetensors + write_file_atomic. Throws Error(output) / Error(format).
void write_safetensors(const std::string& path, const SafetensorsFile& file);
/// read_file + decode_safetensors. Throws Error(input) / Error(format).
SafetensorsFile read_safetensors(const std::string& path);

}  // namespace partasm::io
