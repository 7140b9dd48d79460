// partasm synth as users run it: files, manifest, statistics, errors and exit codes.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

TEST(SynthCommand, WritesOneGlbPerShapeAndTheManifest) {
    test::TempDir tmp;
    const auto r = test::run_partasm("-q synth --category lamp --count 3 --seed 4 --out-dir " +
                                     test::shell_quote((tmp / "set").string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto m = nlohmann::json::parse(test::read_text(tmp / "set" / "manifest.json"));
    EXPECT_EQ(m["seed"], 4);
    ASSERT_EQ(m["shapes"].size(), 3u);
    for (const auto& s : m["shapes"]) {
        EXPECT_EQ(s["category"], "lamp");
        EXPECT_TRUE(fs::exists(tmp / "set" / s["file"].get<std::string>()));
    }
    // The same command again gives the same bytes.
    const auto r2 = test::run_partasm("-q synth --category lamp --count 3 --seed 4 --out-dir " +
                                      test::shell_quote((tmp / "again").string()));
    ASSERT_EQ(r2.exit_code, 0) << r2.err;
    for (const auto& e : fs::directory_iterator(tmp / "set"))
        EXPECT_EQ(test::read_text(e.path()), test::read_text(tmp / "again" / e.path().filename()))
            << e.path();
}

TEST(SynthCommand, StatsAsTextAndJson) {
    const auto text = test::run_partasm("-q synth --count 20 --stats");
    ASSERT_EQ(text.exit_code, 0) << text.err;
    EXPECT_NE(text.out.find("part count histogram"), std::string::npos) << text.out;
    const auto json = test::run_partasm("-q synth --category chair --count 20 --json");
    ASSERT_EQ(json.exit_code, 0) << json.err;
    const auto j = nlohmann::json::parse(json.out);
    EXPECT_EQ(j["shapes"], 20);
    EXPECT_TRUE(j["categories"].contains("chair"));
}

TEST(SynthCommand, UsageAndOutputErrorsHaveTheirExitCodes) {
    EXPECT_EQ(test::run_partasm("synth --category desk --count 1 --stats").exit_code, 1);
    EXPECT_EQ(test::run_partasm("-q synth --category sofa --count 1 --stats").exit_code, 0);
    EXPECT_EQ(test::run_partasm("synth --count 1").exit_code, 1);  // neither --out-dir nor --stats
    test::TempDir tmp;
    test::write_text(tmp / "file", "x");
    const auto r =
        test::run_partasm("synth --count 1 --out-dir " + test::shell_quote((tmp / "file").string()));
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_NE(r.err.find("file"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace partasm
