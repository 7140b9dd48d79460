// scripts/candidate-scores.py: the mean physical scores of `eval --candidates` files (the
// refinement's before and after in docs/assembly.md "Refinement").
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

std::string script() {
    return test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/scripts/candidate-scores.py");
}

struct Sample {
    int parts_correct = 0;
    int penetrating_pairs = 0;
    int components = 1;
    double mean_gap = 0.0, max_gap = 0.0, max_penetration = 0.0;
};

/// A candidates file: per shape (id, parts) its samples.
void write_candidates(const std::string& path,
                      const std::vector<std::pair<std::string, int>>& shapes,
                      const std::vector<std::vector<Sample>>& samples, bool gaps = true) {
    std::ofstream out(path);
    for (std::size_t i = 0; i < shapes.size(); ++i) {
        nlohmann::json line = {{"shape_id", shapes[i].first},
                               {"category", "chair"},
                               {"parts", shapes[i].second},
                               {"samples", nlohmann::json::array()}};
        for (const Sample& s : samples[i]) {
            nlohmann::json j = {{"scd", 0.01},
                                {"parts_correct", s.parts_correct},
                                {"contacts", 2},
                                {"contacts_correct", 1},
                                {"penetrating_pairs", s.penetrating_pairs},
                                {"contact_pairs", 2},
                                {"components", s.components},
                                {"inside_fraction", 0.0},
                                {"agreement", 0.0},
                                {"asymmetry", 0.002}};
            if (gaps) {
                j["mean_gap"] = s.mean_gap;
                j["max_gap"] = s.max_gap;
                j["max_penetration"] = s.max_penetration;
            }
            line["samples"].push_back(j);
        }
        out << line.dump() << '\n';
    }
}

// Two shapes: the means over them, per file, and the second file's differences from the first.
TEST(CandidateScoresScript, PrintsTheMeansAndTheirDifferences) {
    test::TempDir dir;
    const std::string a = (dir / "a.jsonl").string(), b = (dir / "b.jsonl").string();
    const std::vector<std::pair<std::string, int>> shapes = {{"s1", 4}, {"s2", 2}};
    // a: PA 1/4 and 2/2 (per shape 62.5 %); one shape sound; gaps 10 and 30 (x 1000): mean 20.
    write_candidates(a, shapes, {{{1, 1, 1, 0.010, 0.020, 0.008}}, {{2, 0, 1, 0.030, 0.040, 0.0}}});
    // b: PA 3/4 and 2/2 (87.5 %); both sound; gaps 4 and 6: mean 5 (-15).
    write_candidates(b, shapes, {{{3, 0, 1, 0.004, 0.005, 0.0}}, {{2, 0, 1, 0.006, 0.007, 0.0}}});
    const test::RunResult r = test::run_shell(
        "python3 " + script() + " " + test::shell_quote(a) + " " + test::shell_quote(b), 60);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("2 shapes, sample 0"), std::string::npos) << r.out;
    const auto row_a = r.out.find(a), row_b = r.out.find(b);
    ASSERT_NE(row_a, std::string::npos) << r.out;
    ASSERT_NE(row_b, std::string::npos) << r.out;
    const std::string line_a = r.out.substr(row_a, r.out.find('\n', row_a) - row_a);
    const std::string line_b = r.out.substr(row_b, r.out.find('\n', row_b) - row_b);
    EXPECT_NE(line_a.find("62.50"), std::string::npos) << line_a;  // PA per shape
    EXPECT_NE(line_a.find("20.00"), std::string::npos) << line_a;  // mean gap x 1000
    EXPECT_NE(line_a.find("50.00"), std::string::npos) << line_a;  // sound shapes %
    EXPECT_NE(line_b.find("87.50 +25.00"), std::string::npos) << line_b;
    EXPECT_NE(line_b.find("5.00 -15.00"), std::string::npos) << line_b;
    EXPECT_NE(line_b.find("100.00 +50.00"), std::string::npos) << line_b;
}

TEST(CandidateScoresScript, RefusesDifferentShapesOldFilesAndMissingSamples) {
    test::TempDir dir;
    const std::string a = (dir / "a.jsonl").string(), b = (dir / "b.jsonl").string(),
                      old = (dir / "old.jsonl").string();
    write_candidates(a, {{"s1", 4}, {"s2", 2}}, {{{1}}, {{2}}});
    write_candidates(b, {{"s1", 4}}, {{{1}}});
    write_candidates(old, {{"s1", 4}}, {{{1}}}, false);
    const test::RunResult r = test::run_shell(
        "python3 " + script() + " " + test::shell_quote(a) + " " + test::shell_quote(b), 60);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("cover different shapes"), std::string::npos) << r.err;
    const test::RunResult o =
        test::run_shell("python3 " + script() + " " + test::shell_quote(old), 60);
    EXPECT_NE(o.exit_code, 0);
    EXPECT_NE(o.err.find("no 'mean_gap'"), std::string::npos) << o.err;
    const test::RunResult k =
        test::run_shell("python3 " + script() + " --sample 3 " + test::shell_quote(a), 60);
    EXPECT_NE(k.exit_code, 0);
    EXPECT_NE(k.err.find("no sample 3"), std::string::npos) << k.err;
}

}  // namespace
}  // namespace partasm
