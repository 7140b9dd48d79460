#include "tests/support/test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace partasm::test {

namespace fs = std::filesystem;

fs::path data_dir() { return PARTASM_TEST_DATA_DIR; }
fs::path shared_dir() { return fs::weakly_canonical(fs::path(PARTASM_SHARED_DIR)); }
std::string executable() { return PARTASM_EXECUTABLE; }

TempDir::TempDir() {
    static std::atomic<int> counter{0};
    std::random_device rd;
    path_ = fs::temp_directory_path() /
            ("partasm-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" +
             std::to_string(rd() % 100000));
    fs::create_directories(path_);
}

TempDir::~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
}

std::string shell_quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) {
        if (c == '\'')
            out += "'\\''";
        else
            out += c;
    }
    return out + "'";
}

RunResult make_synth_dataset(const fs::path& synth, const fs::path& data,
                             const std::string& category, int count, int seed) {
    const std::string exe = shell_quote(executable());
    return run_shell(exe + " -q synth --category " + shell_quote(category) + " --count " +
                         std::to_string(count) + " --seed " + std::to_string(seed) + " --out-dir " +
                         shell_quote(synth.string()) + " && " + exe + " -q preprocess " +
                         shell_quote(synth.string()) + " --out-dir " + shell_quote(data.string()) +
                         " --seed 7",
                     300);
}

RunResult run_shell(const std::string& command, int timeout_s) {
    TempDir tmp;
    const fs::path out = tmp / "out", err = tmp / "err";
    const std::string full = "timeout -s KILL " + std::to_string(timeout_s) + " sh -c " +
                             shell_quote(command) + " >" + shell_quote(out.string()) + " 2>" +
                             shell_quote(err.string()) + " </dev/null";
    const int status = std::system(full.c_str());
    RunResult r;
    if (WIFEXITED(status))
        r.exit_code = WEXITSTATUS(status);
    else
        r.exit_code = 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    r.out = read_text(out);
    r.err = read_text(err);
    return r;
}

RunResult run_partasm(const std::string& args, int timeout_s) {
    return run_shell(shell_quote(executable()) + " " + args, timeout_s);
}

void write_text(const fs::path& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary);
    f << text;
}

std::string read_text(const fs::path& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

}  // namespace partasm::test
