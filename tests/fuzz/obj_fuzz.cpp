// libFuzzer target: the OBJ reader (import's pre-checks: finite coordinates, material-library
// references, two-vertex faces; then assimp), read in memory with one material library,
// "m.mtl", served when the input names it.
#include <cstddef>
#include <cstdint>

#include "io/import_memory.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace partasm;
    io::ImportOptions o;
    o.max_triangles_per_part = 100'000;
    for (const io::SplitPolicy split : {io::SplitPolicy::node, io::SplitPolicy::components}) {
        o.split = split;
        fuzz::expect_result_or_error([&] {
            io::MemoryModel m{"fuzz.obj", "dir/fuzz.obj", std::string(fuzz::bytes_of(data, size)),
                              [](const std::string& p) -> std::string {
                                  if (p == "dir/m.mtl") return "newmtl a\nKd 1 0 0\nmap_Kd t.png\n";
                                  throw Error(ErrorKind::input, p + ": not in the archive");
                              }};
            (void)io::import_scene_from_memory(m, o);
        });
    }
    return 0;
}
