// partasm without libtorch and partasm-torch (docs/architecture.md "Two executables").
#include <gtest/gtest.h>

#include <filesystem>

#include "io/assembly_report.h"
#include "io/export.h"
#include "pipeline/geometry/scramble.h"
#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;
using test::shell_quote;

std::string torch_exe() {
    return (fs::path(test::executable()).parent_path() / "partasm-torch").string();
}

TEST(TwoExecutables, PartasmDoesNotLinkLibtorch) {
    const auto r = test::run_shell("ldd " + shell_quote(test::executable()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.find("torch"), std::string::npos) << r.out;
    const auto t = test::run_shell("ldd " + shell_quote(torch_exe()));
    EXPECT_NE(t.out.find("libtorch"), std::string::npos) << t.out;
}

TEST(TwoExecutables, TrainAndEvalRunInPartasmTorch) {
    auto r = test::run_partasm("train --help");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("Usage: partasm train"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--data"), std::string::npos) << r.out;
    r = test::run_partasm("--threads 1 -q eval --help");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("--model"), std::string::npos) << r.out;
    // Errors come from partasm-torch's parser, with partasm's exit codes.
    r = test::run_partasm("train --no-such-flag");
    EXPECT_EQ(r.exit_code, 1) << r.err;
}

TEST(TwoExecutables, MissingPartasmTorchIsAnInputError) {
    test::TempDir dir;
    fs::copy_file(test::executable(), dir.path() / "partasm");
    const auto r =
        test::run_shell(shell_quote((dir.path() / "partasm").string()) + " train --help");
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("partasm-torch"), std::string::npos) << r.err;
    // Commands that need no libtorch still run.
    EXPECT_EQ(
        test::run_shell(shell_quote((dir.path() / "partasm").string()) + " --version").exit_code,
        0);
}

// --device has one default, auto, in every command that takes it; partasm's auto is its own CPU
// engine, so a default assemble needs no partasm-torch.
TEST(TwoExecutables, DeviceHasOneDefaultEverywhere) {
    for (const char* cmd : {"assemble", "eval", "train"}) {
        const auto r = test::run_partasm(std::string(cmd) + " --help");
        ASSERT_EQ(r.exit_code, 0) << cmd << r.err;
        const std::size_t at = r.out.find("--device");
        ASSERT_NE(at, std::string::npos) << cmd;
        const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
        EXPECT_NE(line.find("=auto"), std::string::npos) << cmd << ": " << line;
    }
    test::TempDir dir;
    fs::copy_file(test::executable(), dir.path() / "partasm");
    const auto s = pipeline::scramble_scene(test::make_chair_scene(), 3);
    io::export_scene(s.kit, (dir.path() / "kit.glb").string());
    const std::string alone = shell_quote((dir.path() / "partasm").string());
    const std::string kit = shell_quote((dir.path() / "kit.glb").string());
    const std::string model = std::string(PARTASM_SOURCE_DIR) + "/assets/models/network";
    if (!fs::exists(model + "/model.json")) GTEST_SKIP() << "no bundled model";
    const auto r = test::run_shell("PARTASM_DEFAULT_MODEL=" + shell_quote(model) + " " + alone +
                                   " -q assemble " + kit + " -o " +
                                   shell_quote((dir.path() / "out.glb").string()));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir.path() / "out.glb"));
    const auto cuda = test::run_shell(alone + " -q assemble " + kit + " --device cuda -o " +
                                      shell_quote((dir.path() / "cuda.glb").string()));
    EXPECT_EQ(cuda.exit_code, 2) << cuda.err;
    EXPECT_NE(cuda.err.find("partasm-torch"), std::string::npos) << cuda.err;
}

// The engine (partasm) and libtorch (partasm-torch) assemble a kit with the bundled model alike:
// the same transforms within 1e-3 (so the same selected sample).
TEST(TwoExecutables, EngineAndLibtorchAssembleAlike) {
    test::TempDir dir;
    const auto s = pipeline::scramble_scene(test::make_chair_scene(), 3);
    io::export_scene(s.kit, (dir.path() / "kit.glb").string());
    const std::string args =
        " -q assemble " + shell_quote((dir.path() / "kit.glb").string()) + " --samples 3 --seed 2";
    const auto a = test::run_shell(shell_quote(test::executable()) + args + " -o " +
                                   shell_quote((dir.path() / "a.glb").string()) + " --report " +
                                   shell_quote((dir.path() / "a.json").string()));
    const auto b = test::run_shell(shell_quote(torch_exe()) + args + " -o " +
                                   shell_quote((dir.path() / "b.glb").string()) + " --report " +
                                   shell_quote((dir.path() / "b.json").string()));
    if (a.exit_code == 3 && a.err.find("default model") != std::string::npos)
        GTEST_SKIP() << "no bundled model";
    ASSERT_EQ(a.exit_code, 0) << a.err;
    ASSERT_EQ(b.exit_code, 0) << b.err;
    const io::AssemblyReport ra = io::read_assembly_report((dir.path() / "a.json").string());
    const io::AssemblyReport rb = io::read_assembly_report((dir.path() / "b.json").string());
    EXPECT_EQ(ra.model, rb.model);
    // Both kept the same candidate by the default rule, and say so.
    ASSERT_EQ(ra.selection.candidates.size(), 3u);
    ASSERT_EQ(rb.selection.candidates.size(), 3u);
    EXPECT_EQ(ra.selection.rule, "symmetry");
    EXPECT_EQ(ra.selection.chosen, rb.selection.chosen);
    ASSERT_EQ(ra.parts.size(), rb.parts.size());
    for (std::size_t i = 0; i < ra.parts.size(); ++i) {
        EXPECT_EQ(ra.parts[i].name, rb.parts[i].name);
        EXPECT_LT((ra.parts[i].matrix - rb.parts[i].matrix).cwiseAbs().maxCoeff(), 1e-3)
            << ra.parts[i].name;
    }
}

}  // namespace
}  // namespace partasm
