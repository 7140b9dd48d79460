// scripts/library-curve.sh: the template library's learning curve, one row per fraction of the
// real corpus's designs held (templates --keep), evaluated left one out and on the val sets.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> cells(const std::string& row) {
    std::vector<std::string> out;
    std::stringstream in(row);
    std::string cell;
    std::getline(in, cell, '|');  // before the first bar
    while (std::getline(in, cell, '|')) {
        const auto b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
        if (b != std::string::npos) out.push_back(cell.substr(b, e - b + 1));
    }
    return out;
}

TEST(LibraryCurveScript, OneRowPerFractionOfTheRealDesignsHeld) {
    test::TempDir dir;
    // Lamps stand in for synth, tables for the real corpus (its train split is what --keep draws).
    const test::RunResult lamps = test::make_synth_dataset(dir / "ls", dir / "lamps", "lamp", 6, 3);
    ASSERT_EQ(lamps.exit_code, 0) << lamps.err;
    const test::RunResult tables =
        test::make_synth_dataset(dir / "ts", dir / "tables", "table", 12, 5);
    ASSERT_EQ(tables.exit_code, 0) << tables.err;
    const std::string bin = fs::path(PARTASM_EXECUTABLE).parent_path().string();
    const test::RunResult r = test::run_shell(
        "SYNTH=" + test::shell_quote((dir / "lamps").string()) +
            " CORPUS_ALL=" + test::shell_quote((dir / "tables").string()) +
            " CORPUS=/nonexistent CATALOG=/nonexistent KEEP='0 1' THREADS=1 bash " +
            test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/scripts/library-curve.sh") + " " +
            test::shell_quote(bin) + " " + test::shell_quote((dir / "out").string()),
        300);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, test::read_text(dir / "out" / "curve.md"));
    const auto none = r.out.find("\n| 0 | ");
    const auto all = r.out.find("\n| 1 | ");
    ASSERT_NE(none, std::string::npos) << r.out;
    ASSERT_NE(all, std::string::npos) << r.out;
    const auto c0 = cells(r.out.substr(none + 1, r.out.find('\n', none + 1) - none - 1));
    const auto c1 = cells(r.out.substr(all + 1, r.out.find('\n', all + 1) - all - 1));
    ASSERT_EQ(c0.size(), 6u) << r.out;
    ASSERT_EQ(c1.size(), 6u) << r.out;
    // More templates with the tables held; the tables' train split scored either way, and the
    // val sets that are missing are a dash.
    EXPECT_LT(std::stoi(c0[1]), std::stoi(c1[1])) << r.out;
    EXPECT_NE(c0[2].find(" of "), std::string::npos) << r.out;
    const auto total = [](const std::string& c) {
        const auto of = c.find(" of ");
        return c.substr(of, c.find(" (") - of);
    };
    EXPECT_EQ(total(c0[2]), total(c1[2])) << r.out;
    EXPECT_EQ(c1[3], "0 of 0 (0.0 %)") << r.out;
    EXPECT_EQ(c1[4], "-");
    EXPECT_EQ(c1[5], "-");
}

}  // namespace
}  // namespace partasm
