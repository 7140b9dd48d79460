// scripts/val-compare.sh: the model-selection table, one row per model, one column per val set,
// pooled PA with the parts right of all (the figure docs/model-card.md's rules are written in).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

std::string script() {
    return test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/scripts/val-compare.sh");
}

TEST(ValCompareScript, OneRowPerModelWithThePartsRightOfAll) {
    test::TempDir dir;
    const std::string data = (dir / "data").string();
    const test::RunResult made = test::make_synth_dataset(dir / "synth", data, "table", 2, 3);
    ASSERT_EQ(made.exit_code, 0) << made.err;
    const std::string bin = fs::path(PARTASM_EXECUTABLE).parent_path().string();
    const test::RunResult r = test::run_shell(
        "PARTASM_DEFAULT_MODEL=" +
            test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/assets/models/network") +
            " SYNTH=/nonexistent CORPUS=/nonexistent CATALOG=/nonexistent LOO= EXTRA=" +
            test::shell_quote(data + ":all") + " bash " + script() + " " + test::shell_quote(bin) +
            " default default",
        300);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("| model | data all PA % (parts) |\n|---|---:|\n"), std::string::npos)
        << r.out;
    // Two synth tables of 3 to 15 parts: both rows the same model, the same figure.
    const auto first = r.out.find("| default | ");
    ASSERT_NE(first, std::string::npos) << r.out;
    const auto second = r.out.find("| default | ", first + 1);
    ASSERT_NE(second, std::string::npos) << r.out;
    const std::string row1 = r.out.substr(first, r.out.find('\n', first) - first);
    const std::string row2 = r.out.substr(second, r.out.find('\n', second) - second);
    EXPECT_EQ(row1, row2);
    EXPECT_NE(row1.find(" of "), std::string::npos) << row1;
}

// LOO: a library evaluated on the data set it was made of, each shape's own template left out;
// a model that cannot be (the network) gets "-" in that column and its figures elsewhere.
TEST(ValCompareScript, LeaveOneOutSetsTakeALibraryAndGiveOtherModelsADash) {
    test::TempDir dir;
    const std::string data = (dir / "data").string();
    const test::RunResult made = test::make_synth_dataset(dir / "synth", data, "table", 3, 3);
    ASSERT_EQ(made.exit_code, 0) << made.err;
    const std::string lib = (dir / "lib").string();
    const test::RunResult t = test::run_partasm("-q templates --data " + test::shell_quote(data) +
                                                " --data-split all -o " + test::shell_quote(lib));
    ASSERT_EQ(t.exit_code, 0) << t.err;
    const std::string bin = fs::path(PARTASM_EXECUTABLE).parent_path().string();
    const std::string network = std::string(PARTASM_SOURCE_DIR) + "/assets/models/network";
    const test::RunResult r = test::run_shell(
        "SYNTH=/nonexistent CORPUS=/nonexistent CATALOG=/nonexistent EXTRA=" +
            test::shell_quote(data + ":all") + " LOO=" + test::shell_quote(data + ":all") +
            " bash " + script() + " " + test::shell_quote(bin) + " " + test::shell_quote(lib) +
            " " + test::shell_quote(network),
        300);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("| model | data all PA % (parts) | data all left one out PA % (parts) |"),
              std::string::npos)
        << r.out;
    // The library finds each shape itself (100 %) unless it is left out.
    const auto lrow = r.out.find("| " + lib + " | 100.00 (");
    ASSERT_NE(lrow, std::string::npos) << r.out;
    const std::string row = r.out.substr(lrow, r.out.find('\n', lrow) - lrow);
    EXPECT_EQ(std::count(row.begin(), row.end(), '|'), 4) << row;
    EXPECT_EQ(row.find("| - |"), std::string::npos) << row;
    EXPECT_EQ(row.find("| 100.00 (", 4 + lib.size()), std::string::npos) << row;
    const auto nrow = r.out.find("| " + network + " | ");
    ASSERT_NE(nrow, std::string::npos) << r.out;
    const std::string nline = r.out.substr(nrow, r.out.find('\n', nrow) - nrow);
    EXPECT_NE(nline.find(" of "), std::string::npos) << nline;
    EXPECT_NE(nline.find("| - |"), std::string::npos) << nline;
}

TEST(ValCompareScript, NoModelOrNoDataIsAUsageError) {
    EXPECT_EQ(test::run_shell("bash " + script(), 30).exit_code, 2);
    const test::RunResult r =
        test::run_shell("SYNTH=/nonexistent CORPUS=/nonexistent CATALOG=/nonexistent LOO= bash " +
                            script() + " default",
                        30);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("val-compare: no data set found"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace partasm
