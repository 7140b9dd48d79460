// Reading and writing NumPy .npy arrays (format 1.0, little endian).
#include "io/npy.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cstring>
#include <numeric>

#include "io/atomic_file.h"
#include "io/error.h"

namespace partasm::io {

namespace {

// The format is specified at numpy.org/doc/stable/reference/generated/numpy.lib.format.html;
// this machine (x86-64, like every target partasm builds for) is little-endian.
static_assert(std::endian::native == std::endian::little, "npy writer assumes little-endian");

template <class T>
const char* descr_of();
template <>
const char* descr_of<float>() {
    return "<f4";
}
template <>
const char* descr_of<double>() {
    return "<f8";
}
template <>
const char* descr_of<std::int32_t>() {
    return "<i4";
}
template <>
const char* descr_of<std::int64_t>() {
    return "<i8";
}
template <>
const char* descr_of<std::uint8_t>() {
    return "|u1";
}

std::size_t product(const std::vector<std::size_t>& shape) {
    return std::accumulate(shape.begin(), shape.end(), std::size_t{1}, std::multiplies<>());
}

std::string shape_text(const std::vector<std::size_t>& shape) {
    std::string s = "(";
    for (std::size_t i = 0; i < shape.size(); ++i) {
        s += std::to_string(shape[i]);
        if (shape.size() == 1 || i + 1 < shape.size()) s += ",";
        if (i + 1 < shape.size()) s += " ";
    }
    return s + ")";
}

}  // namespace

std::string encode_npy_header(const std::string& descr, const std::vector<std::size_t>& shape) {
    std::string dict =
        "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape_text(shape) + ", }";
    // Magic (6) + version (2) + length (2) + dict + padding + '\n' is a multiple of 64.
    const std::size_t unpadded = 10 + dict.size() + 1;
    dict.append((64 - unpadded % 64) % 64, ' ');
    dict += '\n';
    std::string out("\x93NUMPY\x01\x00", 8);
    const auto len = static_cast<std::uint16_t>(dict.size());
    out += static_cast<char>(len & 0xff);
    out += static_cast<char>(len >> 8);
    return out + dict;
}

std::size_t npy_item_size(const std::string& descr, const std::string& what) {
    if (descr == "<f4" || descr == "<i4") return 4;
    if (descr == "<f8" || descr == "<i8") return 8;
    if (descr == "|u1" || descr == "<u1") return 1;
    if (descr.size() > 2 && descr.compare(0, 2, "<U") == 0) {
        const std::string digits = descr.substr(2);
        if (digits.find_first_not_of("0123456789") == std::string::npos && digits.size() < 9)
            return 4 * static_cast<std::size_t>(std::stoul(digits));
    }
    throw Error(ErrorKind::format, what + ": unsupported dtype '" + descr + "'");
}

namespace {

// Value of `key` in the header dict, as the raw text up to the next top-level ',' or '}'.
std::string dict_value(const std::string& dict, const std::string& key, const std::string& what) {
    const std::string k = "'" + key + "':";
    const auto at = dict.find(k);
    if (at == std::string::npos) throw Error(ErrorKind::format, what + ": header lacks " + key);
    std::size_t i = at + k.size();
    while (i < dict.size() && dict[i] == ' ') ++i;
    std::size_t j = i;
    int depth = 0;
    for (; j < dict.size(); ++j) {
        const char c = dict[j];
        if (c == '(') ++depth;
        if (c == ')') --depth;
        if (depth == 0 && (c == ',' || c == '}')) break;
    }
    if (dict[i] == '(') j = dict.find(')', i) + 1;
    return dict.substr(i, j - i);
}

void append_utf32(std::string& out, char32_t c) {
    for (int b = 0; b < 4; ++b) out += static_cast<char>((c >> (8 * b)) & 0xff);
}

}  // namespace

std::size_t NpyArray::element_count() const { return product(shape); }

template <class T>
std::vector<T> NpyArray::values() const {
    if (descr != descr_of<T>() && !(sizeof(T) == 1 && descr == "<u1"))
        throw Error(ErrorKind::format,
                    std::string("npy: dtype is '") + descr + "', expected '" + descr_of<T>() + "'");
    std::vector<T> out(element_count());
    PARTASM_ASSERT(data.size() == out.size() * sizeof(T), "npy data size");
    if (!out.empty()) std::memcpy(out.data(), data.data(), data.size());
    return out;
}

std::vector<std::string> NpyArray::strings() const {
    if (descr.compare(0, 2, "<U") != 0)
        throw Error(ErrorKind::format, "npy: dtype is '" + descr + "', expected a unicode array");
    const std::size_t width = npy_item_size(descr, "npy") / 4;
    std::vector<std::string> out;
    for (std::size_t e = 0; e < element_count(); ++e) {
        std::string s;
        for (std::size_t k = 0; k < width; ++k) {
            const auto* p =
                reinterpret_cast<const unsigned char*>(data.data() + 4 * (e * width + k));
            const char32_t c =
                p[0] | (p[1] << 8) | (p[2] << 16) | (static_cast<char32_t>(p[3]) << 24);
            if (c == 0) break;
            if (c < 0x80) {
                s += static_cast<char>(c);
            } else if (c < 0x800) {
                s += static_cast<char>(0xc0 | (c >> 6));
                s += static_cast<char>(0x80 | (c & 0x3f));
            } else if (c < 0x10000) {
                s += static_cast<char>(0xe0 | (c >> 12));
                s += static_cast<char>(0x80 | ((c >> 6) & 0x3f));
                s += static_cast<char>(0x80 | (c & 0x3f));
            } else {
                s += static_cast<char>(0xf0 | (c >> 18));
                s += static_cast<char>(0x80 | ((c >> 12) & 0x3f));
                s += static_cast<char>(0x80 | ((c >> 6) & 0x3f));
                s += static_cast<char>(0x80 | (c & 0x3f));
            }
        }
        out.push_back(std::move(s));
    }
    return out;
}

template <class T>
NpyArray make_npy_array(const T* data, std::size_t count, const std::vector<std::size_t>& shape) {
    PARTASM_ASSERT(product(shape) == count, "npy: shape does not match the element count");
    NpyArray a;
    a.descr = descr_of<T>();
    a.shape = shape;
    a.data.assign(reinterpret_cast<const char*>(data), count * sizeof(T));
    return a;
}

NpyArray make_npy_strings(const std::vector<std::string>& strings) {
    NpyArray a;
    a.data = npy_unicode_bytes(strings, &a.descr);
    a.shape = {strings.size()};
    return a;
}

template <class T>
std::string encode_npy(const T* data, std::size_t count, const std::vector<std::size_t>& shape) {
    const NpyArray a = make_npy_array(data, count, shape);
    return encode_npy_header(a.descr, a.shape) + a.data;
}

std::string npy_unicode_bytes(const std::vector<std::string>& strings, std::string* descr) {
    std::vector<std::u32string> decoded;
    std::size_t width = 1;
    for (const std::string& s : strings) {
        std::u32string u;
        for (std::size_t i = 0; i < s.size();) {
            const auto c0 = static_cast<unsigned char>(s[i]);
            int extra = c0 < 0x80 ? 0 : c0 < 0xe0 ? 1 : c0 < 0xf0 ? 2 : 3;
            char32_t c = extra == 0   ? c0
                         : extra == 1 ? (c0 & 0x1f)
                         : extra == 2 ? (c0 & 0x0f)
                                      : (c0 & 0x07);
            ++i;
            for (int k = 0; k < extra && i < s.size(); ++k, ++i)
                c = (c << 6) | (static_cast<unsigned char>(s[i]) & 0x3f);
            u += c;
        }
        width = std::max(width, u.size());
        decoded.push_back(std::move(u));
    }
    *descr = "<U" + std::to_string(width);
    std::string out;
    for (const std::u32string& u : decoded) {
        for (char32_t c : u) append_utf32(out, c);
        for (std::size_t k = u.size(); k < width; ++k) append_utf32(out, 0);
    }
    return out;
}

std::string encode_npy_strings(const std::vector<std::string>& strings) {
    const NpyArray a = make_npy_strings(strings);
    return encode_npy_header(a.descr, a.shape) + a.data;
}

NpyHeader decode_npy_header(std::string_view bytes, const std::string& what) {
    if (bytes.size() < 10 || bytes.substr(0, 6) != std::string_view("\x93NUMPY", 6))
        throw Error(ErrorKind::format, what + ": not a .npy file");
    const int major = static_cast<unsigned char>(bytes[6]);
    std::size_t header_len = 0, offset = 0;
    if (major == 1) {
        header_len =
            static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
        offset = 10;
    } else if (major == 2 || major == 3) {
        if (bytes.size() < 12) throw Error(ErrorKind::format, what + ": truncated header");
        for (int b = 0; b < 4; ++b)
            header_len |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[8 + b]))
                          << (8 * b);
        offset = 12;
    } else {
        throw Error(ErrorKind::format,
                    what + ": unsupported .npy version " + std::to_string(major));
    }
    if (bytes.size() < offset + header_len)
        throw Error(ErrorKind::format, what + ": truncated header");
    const std::string dict(bytes.substr(offset, header_len));
    NpyHeader h;
    std::string descr = dict_value(dict, "descr", what);
    if (descr.size() < 2) throw Error(ErrorKind::format, what + ": bad descr");
    h.descr = descr.substr(1, descr.size() - 2);
    if (dict_value(dict, "fortran_order", what) != "False")
        throw Error(ErrorKind::format, what + ": Fortran-order arrays are not supported");
    const std::string shape = dict_value(dict, "shape", what);
    std::size_t i = 1;
    while (i < shape.size()) {
        while (i < shape.size() && (shape[i] == ' ' || shape[i] == ',')) ++i;
        if (i >= shape.size() || shape[i] == ')') break;
        std::size_t j = i;
        while (j < shape.size() && std::isdigit(static_cast<unsigned char>(shape[j]))) ++j;
        // At most 15 digits a dimension and 2^40 elements in all: the product cannot wrap.
        if (j == i || j - i > 15) throw Error(ErrorKind::format, what + ": bad shape " + shape);
        h.shape.push_back(std::stoull(shape.substr(i, j - i)));
        i = j;
    }
    double elements = 1;
    for (std::size_t d : h.shape) elements *= double(d);
    if (h.shape.size() > 16 || elements > double(1ull << 40))
        throw Error(ErrorKind::format, what + ": shape " + shape + " is over the size limit");
    h.data_offset = offset + header_len;
    return h;
}

NpyArray decode_npy(std::string_view bytes, const std::string& what) {
    NpyHeader h = decode_npy_header(bytes, what);
    NpyArray a;
    a.descr = std::move(h.descr);
    a.shape = std::move(h.shape);
    const std::size_t need = a.element_count() * npy_item_size(a.descr, what);
    const std::size_t data_at = h.data_offset;
    if (bytes.size() - data_at != need)
        throw Error(ErrorKind::format, what + ": data is " +
                                           std::to_string(bytes.size() - data_at) +
                                           " bytes, shape needs " + std::to_string(need));
    a.data = std::string(bytes.substr(data_at));
    return a;
}

NpyArray read_npy(const std::string& path) { return decode_npy(read_file(path), path); }

template std::string encode_npy<float>(const float*, std::size_t, const std::vector<std::size_t>&);
template std::string encode_npy<double>(const double*, std::size_t,
                                        const std::vector<std::size_t>&);
template std::string encode_npy<std::int32_t>(const std::int32_t*, std::size_t,
                                              const std::vector<std::size_t>&);
template std::string encode_npy<std::int64_t>(const std::int64_t*, std::size_t,
                                              const std::vector<std::size_t>&);
template std::string encode_npy<std::uint8_t>(const std::uint8_t*, std::size_t,
                                              const std::vector<std::size_t>&);
template NpyArray make_npy_array<float>(const float*, std::size_t, const std::vector<std::size_t>&);
template NpyArray make_npy_array<double>(const double*, std::size_t,
                                         const std::vector<std::size_t>&);
template NpyArray make_npy_array<std::int32_t>(const std::int32_t*, std::size_t,
                                               const std::vector<std::size_t>&);
template NpyArray make_npy_array<std::int64_t>(const std::int64_t*, std::size_t,
                                               const std::vector<std::size_t>&);
template NpyArray make_npy_array<std::uint8_t>(const std::uint8_t*, std::size_t,
                                               const std::vector<std::size_t>&);
template std::vector<float> NpyArray::values<float>() const;
template std::vector<double> NpyArray::values<double>() const;
template std::vector<std::int32_t> NpyArray::values<std::int32_t>() const;
template std::vector<std::int64_t> NpyArray::values<std::int64_t>() const;
template std::vector<std::uint8_t> NpyArray::values<std::uint8_t>() const;

}  // namespace partasm::io
