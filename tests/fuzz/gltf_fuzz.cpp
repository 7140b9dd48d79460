// libFuzzer target: the glTF 2.0 readers (import's pre-checks, the out-of-range index count and
// assimp behind them). Inputs starting "glTF" are GLB containers read in memory; others are
// .gltf JSON read from a scratch file (external buffers resolved beside it, refused outside).
#include <cstddef>
#include <cstdint>

#include "io/import.h"
#include "io/import_memory.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace partasm;
    const std::string_view bytes = fuzz::bytes_of(data, size);
    io::ImportOptions o;
    o.max_triangles_per_part = 100'000;
    fuzz::expect_result_or_error([&] {
        if (bytes.substr(0, 4) == "glTF") {
            io::MemoryModel m{"fuzz.glb", "fuzz.glb", std::string(bytes),
                              [](const std::string& p) -> std::string {
                                  throw Error(ErrorKind::input, p + ": not in the archive");
                              }};
            (void)io::import_scene_from_memory(m, o);
        } else {
            (void)io::import_scene(fuzz::scratch_file(bytes, ".gltf"), o);
        }
    });
    return 0;
}
