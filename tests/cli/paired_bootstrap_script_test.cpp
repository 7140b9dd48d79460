// scripts/paired-bootstrap.py: the PA difference of two evaluations of the same shapes with a
// paired bootstrap interval (the ablation figures of docs/model-card.md).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

std::string script() {
    return test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/scripts/paired-bootstrap.py");
}

/// An eval report with these shapes' (id, category, pa, parts).
void write_report(const std::string& path,
                  const std::vector<std::tuple<std::string, std::string, double, int>>& shapes) {
    nlohmann::json j;
    j["shapes"] = nlohmann::json::array();
    for (const auto& [id, category, pa, parts] : shapes)
        j["shapes"].push_back(
            {{"shape_id", id}, {"category", category}, {"pa", pa}, {"parts", parts}});
    std::ofstream(path) << j.dump();
}

TEST(PairedBootstrapScript, PrintsTheDifferenceAndAnIntervalThatHoldsIt) {
    test::TempDir dir;
    const std::string a = (dir / "a.json").string(), b = (dir / "b.json").string();
    // B gains 0.5 on the 4-part chair, 0.25 on the 4-part table, nothing on the 2-part lamp: per
    // shape +25 points, pooled (2 + 1 parts of 10) +30.
    write_report(a, {{"c", "chair", 0.25, 4}, {"t", "table", 0.5, 4}, {"l", "lamp", 1.0, 2}});
    write_report(b, {{"c", "chair", 0.75, 4}, {"t", "table", 0.75, 4}, {"l", "lamp", 1.0, 2}});
    const test::RunResult r = test::run_shell(
        "python3 " + script() + " " + test::shell_quote(a) + " " + test::shell_quote(b), 60);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("per shape: B - A = +25.0 PA points"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("pooled: B - A = +30.0 PA points"), std::string::npos) << r.out;
    // Every resample's per-shape mean lies between the smallest and largest gain (0 and 50).
    const auto at = r.out.find("interval [");
    ASSERT_NE(at, std::string::npos) << r.out;
    double lo = 0.0, hi = 0.0;
    ASSERT_EQ(std::sscanf(r.out.c_str() + at, "interval [%lf, %lf]", &lo, &hi), 2) << r.out;
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 50.0);
    EXPECT_LE(lo, 25.0);
    EXPECT_GE(hi, 25.0);
    // One category alone: the chair's +50.
    const test::RunResult c = test::run_shell("python3 " + script() + " " + test::shell_quote(a) +
                                                  " " + test::shell_quote(b) + " --category chair",
                                              60);
    ASSERT_EQ(c.exit_code, 0) << c.err;
    EXPECT_NE(c.out.find("per shape: B - A = +50.0 PA points, 95 % interval [+50.0, +50.0] (1 "
                         "shapes"),
              std::string::npos)
        << c.out;
    // The same seed gives the same interval.
    const test::RunResult again = test::run_shell(
        "python3 " + script() + " " + test::shell_quote(a) + " " + test::shell_quote(b), 60);
    EXPECT_EQ(again.out, r.out);
}

TEST(PairedBootstrapScript, RefusesRunsOverDifferentShapesAndUnreadableFiles) {
    test::TempDir dir;
    const std::string a = (dir / "a.json").string(), b = (dir / "b.json").string();
    write_report(a, {{"c", "chair", 0.25, 4}, {"t", "table", 0.5, 4}});
    write_report(b, {{"c", "chair", 0.75, 4}});
    const test::RunResult r = test::run_shell(
        "python3 " + script() + " " + test::shell_quote(a) + " " + test::shell_quote(b), 60);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("cover different shapes"), std::string::npos) << r.err;
    const test::RunResult missing =
        test::run_shell("python3 " + script() + " " + test::shell_quote(a) + " " +
                            test::shell_quote((dir / "none.json").string()),
                        60);
    EXPECT_NE(missing.exit_code, 0);
    EXPECT_NE(missing.err.find("none.json"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace partasm
