// NumPy .npy files (format version 1.0): plain arrays that `numpy.load` reads without pickle.
// Used by `preprocess --format dgl` for DGL-Net's per-shape arrays (docs/dataset.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace partasm::io {

/// An array as stored in a .npy file: little-endian, C order.
struct NpyArray {
    /// NumPy dtype string: "<f4", "<f8", "<i4", "<i8", "|u1", or "<U<k>" (fixed-width UTF-32).
    std::string descr;
    std::vector<std::size_t> shape;  ///< empty: a scalar
    std::string data;                ///< raw element bytes, product(shape) * item size

    std::size_t element_count() const;
    /// Copies the elements out as T; throws Error(format) when `descr` is not T's dtype.
    template <class T>
    std::vector<T> values() const;
    /// Elements of a "<U<k>" array as UTF-8 strings (trailing NULs dropped).
    std::vector<std::string> strings() const;
};

/// An array of `count` elements of T (float, double, int32, int64, uint8) with `shape`
/// (product(shape) == count, checked by PARTASM_ASSERT).
template <class T>
NpyArray make_npy_array(const T* data, std::size_t count, const std::vector<std::size_t>& shape);
/// A 1-D "<U<k>" array of UTF-8 strings (k = the longest, at least 1), as encode_npy_strings.
NpyArray make_npy_strings(const std::vector<std::string>& strings);

/// The bytes of a .npy file holding `count` elements of T (float, double, int32, int64, uint8)
/// with the given shape (product(shape) == count, checked by PARTASM_ASSERT).
template <class T>
std::string encode_npy(const T* data, std::size_t count, const std::vector<std::size_t>& shape);

/// The bytes of a .npy file holding a 1-D fixed-width unicode array ("<U<k>", k = longest string,
/// at least 1) of UTF-8 strings; numpy loads it as dtype '<U<k>' without pickle.
std::string encode_npy_strings(const std::vector<std::string>& strings);

/// Parses .npy bytes (versions 1.0-3.0, C order, the dtypes above). `what` names the source in
/// errors. Throws Error(format) "<what>: ..." for anything else.
NpyArray decode_npy(std::string_view bytes, const std::string& what = "npy");

/// Reads a .npy file. Throws Error(input) when unreadable, Error(format) when malformed.
NpyArray read_npy(const std::string& path);

/// The header of a .npy file: its dtype (any, e.g. "|O" for pickled objects), its shape and the
/// offset of the data that follows.
struct NpyHeader {
    std::string descr;
    std::vector<std::size_t> shape;
    std::size_t data_offset = 0;
};
/// Parses the header of .npy bytes (versions 1.0-3.0, C order); Error(format) as decode_npy.
NpyHeader decode_npy_header(std::string_view bytes, const std::string& what);
/// The header bytes (version 1.0, padded to a multiple of 64) of dtype `descr` and `shape`.
std::string encode_npy_header(const std::string& descr, const std::vector<std::size_t>& shape);
/// Bytes of one element of `descr` (the dtypes of NpyArray); Error(format) "<what>: ..." otherwise.
std::size_t npy_item_size(const std::string& descr, const std::string& what);
/// UTF-8 strings as "<U<k>" element bytes (k = the longest in code points, at least 1); the dtype
/// is returned in `descr`.
std::string npy_unicode_bytes(const std::vector<std::string>& strings, std::string* descr);

extern template std::string encode_npy<float>(const float*, std::size_t,
                                              const std::vector<std::size_t>&);
extern template std::string encode_npy<double>(const double*, std::size_t,
                                               const std::vector<std::size_t>&);
extern template std::string encode_npy<std::int32_t>(const std::int32_t*, std::size_t,
                                                     const std::vector<std::size_t>&);
extern template std::string encode_npy<std::int64_t>(const std::int64_t*, std::size_t,
                                                     const std::vector<std::size_t>&);
extern template std::string encode_npy<std::uint8_t>(const std::uint8_t*, std::size_t,
                                                     const std::vector<std::size_t>&);
extern template NpyArray make_npy_array<float>(const float*, std::size_t,
                                               const std::vector<std::size_t>&);
extern template NpyArray make_npy_array<double>(const double*, std::size_t,
                                                const std::vector<std::size_t>&);
extern template NpyArray make_npy_array<std::int32_t>(const std::int32_t*, std::size_t,
                                                      const std::vector<std::size_t>&);
extern template NpyArray make_npy_array<std::int64_t>(const std::int64_t*, std::size_t,
                                                      const std::vector<std::size_t>&);
extern template NpyArray make_npy_array<std::uint8_t>(const std::uint8_t*, std::size_t,
                                                      const std::vector<std::size_t>&);
extern template std::vector<float> NpyArray::values<float>() const;
extern template std::vector<double> NpyArray::values<double>() const;
extern template std::vector<std::int32_t> NpyArray::values<std::int32_t>() const;
extern template std::vector<std::int64_t> NpyArray::values<std::int64_t>() const;
extern template std::vector<std::uint8_t> NpyArray::values<std::uint8_t>() const;

}  // namespace partasm::io
