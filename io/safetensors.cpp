// Reading and writing safetensors files, with every header field checked.
#include "io/safetensors.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/error.h"

namespace partasm::io {
namespace {

struct DTypeInfo {
    TensorDType dtype;
    const char* name;
    std::size_t size;
};

constexpr DTypeInfo kDTypes[] = {
    {TensorDType::f64, "F64", 8},      {TensorDType::f32, "F32", 4}, {TensorDType::f16, "F16", 2},
    {TensorDType::bf16, "BF16", 2},    {TensorDType::i64, "I64", 8}, {TensorDType::i32, "I32", 4},
    {TensorDType::i16, "I16", 2},      {TensorDType::i8, "I8", 1},   {TensorDType::u8, "U8", 1},
    {TensorDType::boolean, "BOOL", 1},
};

// The reference implementation refuses headers above 100 MB; so do we (a corrupt length field
// must not make us allocate gigabytes).
constexpr std::uint64_t kMaxHeaderBytes = 100u * 1024u * 1024u;
// Nesting deeper than this is never a valid header; refusing it up front keeps the JSON
// library's recursive destructor away from hostile input.
constexpr int kMaxJsonDepth = 16;

[[noreturn]] void fail(const std::string& what, const std::string& msg) {
    throw Error(ErrorKind::format, what + ": " + msg);
}

bool json_depth_ok(std::string_view text) {
    int depth = 0;
    bool in_string = false;
    bool escape = false;
    for (char c : text) {
        if (in_string) {
            if (escape) {
                escape = false;
            } else if (c == '\\') {
                escape = true;
            } else if (c == '"') {
                in_string = false;
            }
            continue;
        }
        if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxJsonDepth) return false;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return true;
}

// numel * elem with overflow detection; false when it does not fit in 63 bits.
bool checked_bytes(const std::vector<std::int64_t>& shape, std::size_t elem, std::uint64_t& out) {
    unsigned __int128 n = elem;
    for (std::int64_t d : shape) {
        if (d < 0) return false;
        n *= static_cast<unsigned __int128>(d);
        if (n > static_cast<unsigned __int128>(std::numeric_limits<std::int64_t>::max()))
            return false;
    }
    out = static_cast<std::uint64_t>(n);
    return true;
}

}  // namespace

const char* to_string(TensorDType dtype) {
    for (const DTypeInfo& d : kDTypes)
        if (d.dtype == dtype) return d.name;
    return "?";
}

std::size_t dtype_size(TensorDType dtype) {
    for (const DTypeInfo& d : kDTypes)
        if (d.dtype == dtype) return d.size;
    return 0;
}

std::int64_t NamedTensor::numel() const {
    std::int64_t n = 1;
    for (std::int64_t d : shape) n *= d;
    return n;
}

const NamedTensor* SafetensorsFile::find(const std::string& name) const {
    auto it =
        std::lower_bound(tensors.begin(), tensors.end(), name,
                         [](const NamedTensor& t, const std::string& n) { return t.name < n; });
    if (it != tensors.end() && it->name == name) return &*it;
    for (const NamedTensor& t : tensors)  // unsorted input (built by hand)
        if (t.name == name) return &t;
    return nullptr;
}

std::string encode_safetensors(const SafetensorsFile& file) {
    std::vector<const NamedTensor*> order;
    for (const NamedTensor& t : file.tensors) order.push_back(&t);
    std::sort(order.begin(), order.end(),
              [](const NamedTensor* a, const NamedTensor* b) { return a->name < b->name; });
    nlohmann::ordered_json header = nlohmann::ordered_json::object();
    if (!file.metadata.empty()) {
        nlohmann::ordered_json meta = nlohmann::ordered_json::object();
        for (const auto& [k, v] : file.metadata) meta[k] = v;
        header["__metadata__"] = meta;
    }
    std::uint64_t offset = 0;
    for (std::size_t i = 0; i < order.size(); ++i) {
        const NamedTensor& t = *order[i];
        if (t.name.empty() || t.name == "__metadata__")
            throw Error(ErrorKind::format,
                        fmt::format("safetensors: invalid tensor name '{}'", t.name));
        if (i > 0 && order[i - 1]->name == t.name)
            throw Error(ErrorKind::format,
                        fmt::format("safetensors: duplicate tensor '{}'", t.name));
        std::uint64_t bytes = 0;
        if (!checked_bytes(t.shape, dtype_size(t.dtype), bytes) || bytes != t.bytes.size())
            throw Error(ErrorKind::format,
                        fmt::format("safetensors: tensor '{}' has {} bytes, its shape needs {}",
                                    t.name, t.bytes.size(), bytes));
        header[t.name] = {{"dtype", to_string(t.dtype)},
                          {"shape", t.shape},
                          {"data_offsets", {offset, offset + bytes}}};
        offset += bytes;
    }
    std::string text = header.dump();
    while (text.size() % 8 != 0) text.push_back(' ');
    std::string out;
    out.reserve(8 + text.size() + offset);
    const std::uint64_t n = text.size();
    for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
    out += text;
    for (const NamedTensor* t : order) out += t->bytes;
    return out;
}

SafetensorsFile decode_safetensors(std::string_view bytes, const std::string& what) {
    if (bytes.size() < 8)
        fail(what, fmt::format("{} bytes, too short for a header length", bytes.size()));
    std::uint64_t n = 0;
    for (int i = 0; i < 8; ++i)
        n |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
    if (n > kMaxHeaderBytes)
        fail(what, fmt::format("header length {} exceeds the 100 MB limit", n));
    if (n > bytes.size() - 8)
        fail(what, fmt::format("header length {} but only {} bytes follow", n, bytes.size() - 8));
    const std::string_view text = bytes.substr(8, n);
    if (text.empty() || text.front() != '{') fail(what, "header does not start with '{'");
    if (!json_depth_ok(text)) fail(what, "header nests too deeply");
    const nlohmann::json header = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
    if (header.is_discarded() || !header.is_object()) fail(what, "header is not a JSON object");

    const std::string_view buffer = bytes.substr(8 + n);
    SafetensorsFile out;
    struct Span {
        std::uint64_t begin, end;
        std::size_t index;
    };
    std::vector<Span> spans;
    for (const auto& [name, entry] : header.items()) {
        if (name == "__metadata__") {
            if (!entry.is_object()) fail(what, "__metadata__ is not an object");
            for (const auto& [k, v] : entry.items()) {
                if (!v.is_string())
                    fail(what, fmt::format("__metadata__ value '{}' is not a string", k));
                out.metadata[k] = v.get<std::string>();
            }
            continue;
        }
        const std::string where = fmt::format("tensor '{}'", name);
        if (!entry.is_object()) fail(what, where + " is not an object");
        if (!entry.contains("dtype") || !entry["dtype"].is_string())
            fail(what, where + ": no dtype");
        if (!entry.contains("shape") || !entry["shape"].is_array())
            fail(what, where + ": no shape");
        if (!entry.contains("data_offsets") || !entry["data_offsets"].is_array() ||
            entry["data_offsets"].size() != 2)
            fail(what, where + ": data_offsets is not [begin, end]");
        NamedTensor t;
        t.name = name;
        const std::string dtype = entry["dtype"].get<std::string>();
        bool known = false;
        for (const DTypeInfo& d : kDTypes)
            if (dtype == d.name) {
                t.dtype = d.dtype;
                known = true;
            }
        if (!known) fail(what, fmt::format("{}: unknown dtype '{}'", where, dtype));
        for (const auto& d : entry["shape"]) {
            if (!d.is_number_unsigned())
                fail(what, where + ": shape entries must be non-negative integers");
            const std::uint64_t v = d.get<std::uint64_t>();
            if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
                fail(what, where + ": dimension too large");
            t.shape.push_back(static_cast<std::int64_t>(v));
        }
        if (t.shape.size() > 16) fail(what, where + ": more than 16 dimensions");
        const auto& off = entry["data_offsets"];
        if (!off[0].is_number_unsigned() || !off[1].is_number_unsigned())
            fail(what, where + ": data_offsets must be non-negative integers");
        const std::uint64_t b = off[0].get<std::uint64_t>(), e = off[1].get<std::uint64_t>();
        if (b > e || e > buffer.size())
            fail(what, fmt::format("{}: data_offsets [{}, {}] outside the {}-byte buffer", where, b,
                                   e, buffer.size()));
        std::uint64_t need = 0;
        if (!checked_bytes(t.shape, dtype_size(t.dtype), need) || need != e - b)
            fail(what, fmt::format("{}: {} bytes in data_offsets, shape and dtype need {}", where,
                                   e - b, need));
        t.bytes.assign(buffer.data() + b, e - b);
        spans.push_back({b, e, out.tensors.size()});
        out.tensors.push_back(std::move(t));
    }
    // The format requires the tensors to tile the buffer: no overlap (two names aliasing the same
    // bytes) and no hole (trailing garbage or hidden data).
    std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& c) {
        return a.begin != c.begin ? a.begin < c.begin : a.end < c.end;
    });
    std::uint64_t cursor = 0;
    for (const Span& s : spans) {
        if (s.begin != cursor)
            fail(what, fmt::format("tensor '{}' starts at byte {}, expected {} (hole or overlap)",
                                   out.tensors[s.index].name, s.begin, cursor));
        cursor = s.end;
    }
    if (cursor != buffer.size())
        fail(what, fmt::format("tensors cover {} of the {} buffer bytes", cursor, buffer.size()));
    std::sort(out.tensors.begin(), out.tensors.end(),
              [](const NamedTensor& a, const NamedTensor& c) { return a.name < c.name; });
    return out;
}

void write_safetensors(const std::string& path, const SafetensorsFile& file) {
    const std::string bytes = with_context(path, [&] { return encode_safetensors(file); });
    write_file_atomic(path, bytes);
}

SafetensorsFile read_safetensors(const std::string& path) {
    const std::string bytes = read_file(path);
    return decode_safetensors(bytes, path);
}

}  // namespace partasm::io
