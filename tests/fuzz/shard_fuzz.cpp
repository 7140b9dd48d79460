// libFuzzer target: HDF5 data-set shards (io/dataset.h read_hdf5_shard: every shape's datasets
// checked against the limits of io/shape_record.h before they are read). The input is the
// shard file. A crash inside libhdf5 itself is reported upstream, not worked around here
// (docs/dataset.md "Limits").
#include <cstddef>
#include <cstdint>

#include "io/dataset.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace partasm;
    fuzz::expect_result_or_error(
        [&] { (void)io::read_hdf5_shard(fuzz::scratch_file(fuzz::bytes_of(data, size), ".h5")); });
    return 0;
}
