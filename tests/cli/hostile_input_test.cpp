// Hostile inputs through every command a user would run on them (issue 19's findings kept as a
// regression suite; the inputs are written by tests/support/hostile_inputs.cpp): each command
// either succeeds or exits 2 with exactly one error line naming the file once, never crashes or
// hangs, never prints a control character from the file and never leaves an output behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "io/export.h"
#include "pipeline/geometry/scramble.h"
#include "tests/support/fixtures.h"
#include "tests/support/hostile_inputs.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;
using test::shell_quote;

// The checks every (input, command) pair must pass; `out` is the output the command writes.
void expect_clean_outcome(const test::HostileFile& f, const std::string& command,
                          const test::RunResult& r, const fs::path& out) {
    const std::string what = f.name + ": " + command + "\n" + r.err;
    EXPECT_LT(r.exit_code, 128) << "crashed or timed out: " << what;
    EXPECT_EQ(r.exit_code, f.readable ? 0 : 2) << what;
    for (const std::string* s : {&r.out, &r.err})
        EXPECT_EQ(s->find('\x1b'), std::string::npos) << "a terminal escape printed: " << what;
    if (r.exit_code == 0) {
        EXPECT_TRUE(out.empty() || fs::exists(out)) << what;
        return;
    }
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << what;
    EXPECT_EQ(r.err.rfind("partasm: error: ", 0), 0u) << what;
    const std::string file = f.path.string();
    const auto first = r.err.find(file);
    EXPECT_NE(first, std::string::npos) << "names the file: " << what;
    EXPECT_EQ(r.err.find(file + ": " + file), std::string::npos) << "named twice: " << what;
    EXPECT_TRUE(out.empty() || !fs::exists(out)) << "left an output behind: " << what;
}

TEST(HostileInput, SceneFilesThroughEveryCommand) {
    test::TempDir dir;
    const auto files = test::write_hostile_scenes(dir / "in");
    int k = 0;
    for (const test::HostileFile& f : files) {
        const std::string in = shell_quote(f.path.string());
        const fs::path o = dir / ("out" + std::to_string(k++));
        fs::create_directories(o);
        const std::vector<std::pair<std::string, fs::path>> commands = {
            {"info " + in, {}},
            {"info --json " + in, {}},
            {"convert " + in + " " + shell_quote((o / "c.glb").string()), o / "c.glb"},
            {"normalize " + in + " -o " + shell_quote((o / "n.obj").string()), o / "n.obj"},
            {"sample " + in + " -n 64 -o " + shell_quote((o / "s.ply").string()), o / "s.ply"},
            {"scramble " + in + " -o " + shell_quote((o / "k.glb").string()), o / "k.glb"},
        };
        for (const auto& [command, out] : commands)
            expect_clean_outcome(f, command, test::run_partasm(command, 60), out);
    }
}

// Named for the EGL group of make asan-test (Mesa's llvmpipe leaks at exit; Makefile).
TEST(HostileInputRender, EveryFileRendersOrFailsWithOneLine) {
    test::TempDir dir;
    const auto files = test::write_hostile_scenes(dir / "in");
    int k = 0;
    for (const test::HostileFile& f : files) {
        const fs::path out = dir / ("r" + std::to_string(k++) + ".png");
        const std::string command = "render " + shell_quote(f.path.string()) + " -o " +
                                    shell_quote(out.string()) + " --width 64 --height 64";
        expect_clean_outcome(f, command, test::run_partasm(command, 60), out);
    }
}

TEST(HostileInput, ABatchRecordsEachHostileFileAndGoesOn) {
    test::TempDir dir;
    const auto files = test::write_hostile_scenes(dir / "in");
    io::export_scene(test::make_chair_scene(), (dir / "in" / "good_chair.glb").string());
    const auto r =
        test::run_partasm("preprocess " + shell_quote((dir / "in").string()) + " --out-dir " +
                              shell_quote((dir / "ds").string()) + " -n 32 --progress none",
                          120);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string failures = test::read_text(dir / "ds" / "failures.jsonl");
    std::size_t unreadable = 0;
    for (const test::HostileFile& f : files) {
        if (f.readable) continue;
        ++unreadable;
        EXPECT_NE(failures.find(f.path.filename().string()), std::string::npos) << f.name << "\n"
                                                                                << failures;
    }
    EXPECT_EQ(std::size_t(std::count(failures.begin(), failures.end(), '\n')), unreadable)
        << failures;
    EXPECT_EQ(failures.find('\x1b'), std::string::npos);
}

TEST(HostileInput, SpoiltModelFilesAreInputErrors) {
    const fs::path model = fs::path(PARTASM_SOURCE_DIR) / "assets" / "models" / "default";
    if (!fs::exists(model / "model.json")) GTEST_SKIP() << "no bundled model";
    test::TempDir dir;
    io::export_scene(pipeline::scramble_scene(test::make_chair_scene(), 1).kit,
                     (dir / "kit.glb").string());
    for (const test::HostileFile& m : test::write_hostile_models(model, dir.path())) {
        const fs::path out = m.path / "out.glb";
        const std::string command = "assemble " + shell_quote((dir / "kit.glb").string()) +
                                    " --model " + shell_quote(m.path.string()) + " -o " +
                                    shell_quote(out.string());
        const auto r = test::run_partasm(command, 60);
        const std::string what = m.name + "\n" + r.err;
        EXPECT_EQ(r.exit_code, 2) << what;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what;
        EXPECT_EQ(r.err.rfind("partasm: error: ", 0), 0u) << what;
        EXPECT_NE(r.err.find(m.path.string()), std::string::npos) << "names the model: " << what;
        EXPECT_FALSE(fs::exists(out)) << what;
    }
}

}  // namespace
}  // namespace partasm
