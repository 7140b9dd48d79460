// libFuzzer target: assembly reports (io/assembly_report.h, the JSON that `assemble --report`
// writes and `diff` and `assemble --poses` read). What parses must write and parse back the same.
#include <cstddef>
#include <cstdint>

#include "io/assembly_report.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace partasm;
    fuzz::expect_result_or_error([&] {
        const io::AssemblyReport r =
            io::parse_assembly_report(std::string(fuzz::bytes_of(data, size)), "fuzz");
        const io::AssemblyReport again = io::parse_assembly_report(io::assembly_report_json(r));
        if (again.parts.size() != r.parts.size()) __builtin_trap();
    });
    return 0;
}
