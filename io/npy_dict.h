// A NumPy .npy file holding one pickled dict of arrays: what `numpy.save(path, {"name": array})`
// writes and `numpy.load(path, allow_pickle=True).item()` reads back. DGL-Net's data loader reads
// its per-shape data this way (`preprocess --format dgl`, docs/dataset.md).
//
// Writing: dtype object, shape (), then a pickle (protocol 3) that calls only `numpy.array` and
// `numpy.ndarray`: the dict, each value `numpy.array(numpy.ndarray(shape, dtype, buffer))` (a
// writable copy). Reading: that form and the one `numpy.save` itself writes (protocols 2 to 5:
// `numpy.core.multiarray._reconstruct` / `numpy._core.multiarray._reconstruct` with BUILD states,
// `numpy.dtype`, memo opcodes), values that are arrays of the dtypes of io/npy.h. Nothing else
// is called: any other global, or an opcode outside that subset, is Error(format), so an
// untrusted file cannot run code (unlike Python's own unpickler).
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/npy.h"

namespace partasm::io {

/// The dict's entries in file order (keys are unique).
using NpyDict = std::vector<std::pair<std::string, NpyArray>>;

/// The bytes of the .npy file (see the top of this file). Keys must be unique (PARTASM_ASSERT).
std::string encode_npy_dict(const NpyDict& dict);

/// Parses such a file; `what` names the source in errors. Throws Error(format) "<what>: ..." for
/// anything that is not a dict of arrays in the subset above.
NpyDict decode_npy_dict(std::string_view bytes, const std::string& what = "npy");

/// Reads a file. Throws Error(input) when unreadable, Error(format) when malformed.
NpyDict read_npy_dict(const std::string& path);

/// The entry `key`; throws Error(format) "<what>: no '<key>'" when absent.
const NpyArray& npy_dict_at(const NpyDict& dict, const std::string& key, const std::string& what);
/// The entry `key`, or nullptr.
const NpyArray* npy_dict_find(const NpyDict& dict, const std::string& key);

}  // namespace partasm::io
