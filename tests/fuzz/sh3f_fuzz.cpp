// libFuzzer target: furniture libraries (.sh3f: a ZIP with a PluginFurnitureCatalog.properties
// and the models it names). The input is the archive; the catalog is read and its first entries
// imported.
#include <cstddef>
#include <cstdint>

#include "io/sh3f_library.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace partasm;
    fuzz::expect_result_or_error([&] {
        const io::Sh3fLibrary lib(fuzz::scratch_file(fuzz::bytes_of(data, size), ".sh3f"));
        io::ImportOptions o;
        o.max_triangles_per_part = 100'000;
        for (const io::Sh3fEntry& e : lib.catalog().entries) {
            if (e.index > 3) break;
            fuzz::expect_result_or_error([&] { (void)lib.import_entry(e.index, o); });
        }
    });
    return 0;
}
