// Reads a model through the installed partasm::io and prints its part count.
#include <cstdio>

#include "io/error.h"
#include "io/import.h"
#include "io/version.h"

int main(int argc, char** argv) {
    if (argc < 2) return 1;
    try {
        const partasm::io::Scene s = partasm::io::import_scene(argv[1]);
        std::printf("partasm %s: %zu parts\n", partasm::version_string(), s.parts.size());
        return 0;
    } catch (const partasm::Error& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
}
