// Finding partasm-torch beside the running executable and handing a command over to it.
#include "cli/torch_binary.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "io/error.h"

namespace partasm::cli {

namespace {
char** g_argv = nullptr;
}

std::string torch_executable() {
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    const std::filesystem::path dir = ec ? std::filesystem::path(".") : self.parent_path();
    return (dir / "partasm-torch").string();
}

void set_process_arguments(char** argv) { g_argv = argv; }

std::string subcommand_of(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--threads") {
            ++i;  // its value
            continue;
        }
        if (!a.empty() && a[0] == '-') continue;
        return a;
    }
    return {};
}

void exec_torch_binary() {
    const std::string exe = torch_executable();
    if (g_argv) execv(exe.c_str(), g_argv);
    throw Error(ErrorKind::input, fmt::format("partasm-torch ({}): {}; train, eval and --device "
                                              "cuda|auto need the libtorch executable "
                                              "installed next to partasm",
                                              exe, g_argv ? std::strerror(errno) : "no arguments"));
}

}  // namespace partasm::cli
