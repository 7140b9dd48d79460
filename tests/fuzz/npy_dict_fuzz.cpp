// libFuzzer target: pickled dicts of arrays in .npy files (io/npy_dict.h, what `preprocess
// --format dgl` writes and DGL-Net data sets hold). What parses must encode and parse back the
// same entries.
#include <cstddef>
#include <cstdint>

#include "io/npy_dict.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace partasm;
    fuzz::expect_result_or_error([&] {
        const io::NpyDict d = io::decode_npy_dict(fuzz::bytes_of(data, size), "fuzz");
        // Keys may repeat in a hand-made pickle only as later SETITEMs, which replace: unique.
        const io::NpyDict again = io::decode_npy_dict(io::encode_npy_dict(d), "again");
        if (again.size() != d.size()) __builtin_trap();
        for (std::size_t k = 0; k < d.size(); ++k)
            if (again[k].first != d[k].first || again[k].second.data != d[k].second.data)
                __builtin_trap();
    });
    return 0;
}
