// scripts/refine-scores.sh: the gaps and penetration of evaluated assemblies with and without
// each refinement step, one table per val set (docs/assembly.md "Refinement").
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

std::string script() {
    return test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/scripts/refine-scores.sh");
}

TEST(RefineScoresScript, OneTablePerSetOneRowPerStepAndARerunKeepsTheFiles) {
    test::TempDir dir;
    const std::string data = (dir / "data").string(), out = (dir / "out").string();
    const test::RunResult made = test::make_synth_dataset(dir / "synth", data, "table", 2, 3);
    ASSERT_EQ(made.exit_code, 0) << made.err;
    const std::string bin = fs::path(PARTASM_EXECUTABLE).parent_path().string();
    const std::string run =
        "SYNTH=/nonexistent CORPUS=/nonexistent CATALOG=" + test::shell_quote(data) +
        " STEPS='none contact' bash " + script() + " " + test::shell_quote(bin) + " " +
        test::shell_quote(out);
    const test::RunResult r = test::run_shell(run, 300);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("## catalog (" + data + ", all)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("2 shapes, sample 0"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(out + "/catalog-none.jsonl "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(out + "/catalog-contact.jsonl "), std::string::npos) << r.out;
    EXPECT_TRUE(fs::exists(fs::path(out) / "catalog-contact.jsonl"));
    EXPECT_FALSE(fs::exists(fs::path(out) / "catalog-contact.jsonl.tmp"));
    // A second run finds the files and evaluates nothing: the same table.
    const auto stamp = fs::last_write_time(fs::path(out) / "catalog-none.jsonl");
    const test::RunResult again = test::run_shell(run, 300);
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(again.out, r.out);
    EXPECT_EQ(fs::last_write_time(fs::path(out) / "catalog-none.jsonl"), stamp);
}

TEST(RefineScoresScript, NoOutputFolderOrNoDataIsAUsageError) {
    EXPECT_EQ(test::run_shell("bash " + script(), 30).exit_code, 2);
    test::TempDir dir;
    const test::RunResult r = test::run_shell(
        "SYNTH=/nonexistent CORPUS=/nonexistent "
        "CATALOG=/nonexistent bash " +
            script() + " " + test::shell_quote((dir / "out").string()),
        30);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("refine-scores: no data set found"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace partasm
