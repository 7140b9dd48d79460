// Finding the bundled default model next to the executable, in the install prefix or the source
// tree.
#include "cli/default_model.h"

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "io/error.h"

namespace partasm::cli {

namespace fs = std::filesystem;

std::string resolve_default_model() {
    std::vector<fs::path> candidates;
    // PARTASM_DEFAULT_MODEL, when set, is the only place looked at (an explicit choice must not
    // fall back silently to another model).
    const char* env = std::getenv("PARTASM_DEFAULT_MODEL");
    if (env && *env) candidates.emplace_back(env);
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec && candidates.empty()) {
        const fs::path dir = exe.parent_path();
        candidates.push_back(dir.parent_path() / "share" / "partasm" / "models" / "default");
        candidates.push_back(dir.parent_path() / "assets" / "models" / "default");
    }
    std::string looked;
    for (const fs::path& c : candidates) {
        if (fs::exists(c / "model.json", ec)) return c.string();
        looked += (looked.empty() ? "" : ", ") + c.string();
    }
    throw Error(ErrorKind::model,
                "no --model given and the bundled default model is missing (looked in " + looked +
                    "); pass --model DIR or set PARTASM_DEFAULT_MODEL");
}

}  // namespace partasm::cli
