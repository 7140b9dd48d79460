// scripts/box-probe.py: box-furniture probes (tables, chairs, shelving units) that preprocess
// into a data set, with the documented parts and proportions.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

std::string script() {
    return test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/scripts/box-probe.py");
}

int objects(const fs::path& obj) {
    std::ifstream in(obj);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) n += line.rfind("o ", 0) == 0;
    return n;
}

TEST(BoxProbeScript, ThreeDesignsInTurnThatPreprocess) {
    test::TempDir dir;
    const std::string out = (dir / "obj").string();
    const test::RunResult r = test::run_shell(
        "python3 " + script() + " " + test::shell_quote(out) + " --count 6 --seed 3", 60);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(objects(dir / "obj" / "table_000.obj"), 5);      // top + 4 legs
    EXPECT_EQ(objects(dir / "obj" / "chair_001.obj"), 6);      // seat + 4 legs + back
    const int shelf = objects(dir / "obj" / "shelf_002.obj");  // 2 sides, bottom, top, 0-3 shelves
    EXPECT_GE(shelf, 4);
    EXPECT_LE(shelf, 7);
    EXPECT_TRUE(fs::exists(dir / "obj" / "shelf_005.obj"));
    // With --back every shelving unit gains one part; same seed, same draws otherwise.
    const std::string back = (dir / "back").string();
    ASSERT_EQ(test::run_shell("python3 " + script() + " " + test::shell_quote(back) +
                                  " --count 6 --seed 3 --back",
                              60)
                  .exit_code,
              0);
    EXPECT_EQ(objects(dir / "back" / "shelf_002.obj"), shelf + 1);
    const std::string exe = test::shell_quote(PARTASM_EXECUTABLE);
    const test::RunResult p =
        test::run_shell(exe + " -q preprocess " + test::shell_quote(out) + " --out-dir " +
                            test::shell_quote((dir / "data").string()) + " --seed 7 -n 64",
                        120);
    ASSERT_EQ(p.exit_code, 0) << p.err;
    std::ifstream m(dir / "data" / "manifest.json");
    std::stringstream s;
    s << m.rdbuf();
    EXPECT_NE(s.str().find("\"shape_count\": 6"), std::string::npos) << s.str().substr(0, 400);
}

TEST(BoxProbeScript, ScoreAveragesPerShapePaPerDesign) {
    test::TempDir dir;
    std::ofstream(dir / "eval.json")
        << R"({"shapes": [{"shape_id": "table_000", "pa": 1.0}, {"shape_id": "table_003", "pa": 0.5},
                          {"shape_id": "shelf_002", "pa": 0.0}]})";
    const test::RunResult r = test::run_shell(
        "python3 " + script() + " --score " + test::shell_quote((dir / "eval.json").string()), 60);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "shelf 0.0 table 75.0 all 50.0\n");
    EXPECT_NE(test::run_shell("python3 " + script(), 60).exit_code, 0);  // no OUT_DIR, no --score
}

}  // namespace
}  // namespace partasm
