// The executable as users run it: help, version, info, convert.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/export.h"
#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

TEST(Cli, HelpListsCommandsAndGlobalOptions) {
    const auto r = test::run_partasm("--help");
    EXPECT_EQ(r.exit_code, 0);
    for (const char* s : {"info", "convert", "--threads", "--verbose", "--quiet", "--version"})
        EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

TEST(Cli, VersionCarriesGitHash) {
    const auto r = test::run_partasm("--version");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.out.rfind("partasm 0.", 0), 0u) << r.out;
    EXPECT_NE(r.out.find('('), std::string::npos) << r.out;
}

TEST(Cli, InfoJsonDescribesParts) {
    test::TempDir tmp;
    io::export_scene(test::make_chair_scene(), (tmp / "chair.glb").string());
    const auto r =
        test::run_partasm("info --json " + test::shell_quote((tmp / "chair.glb").string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["parts"].size(), 6u);
    EXPECT_EQ(j["parts"][4]["name"], "seat");
    EXPECT_EQ(j["parts"][4]["triangles"], 12);
    EXPECT_EQ(j["triangles"], 72);
    EXPECT_EQ(j["up_axis"], "+Y");
    EXPECT_EQ(j["unit_scale_m"], 1.0);
    EXPECT_NEAR(j["bounds"]["max"][1].get<double>(), 0.95, 1e-6);
    EXPECT_EQ(j["materials"][1]["name"], "fabric");
}

TEST(Cli, InfoTextGoesToStdoutLogsToStderr) {
    test::TempDir tmp;
    io::export_scene(test::make_chair_scene(), (tmp / "chair.obj").string());
    const auto r = test::run_partasm("info " + test::shell_quote((tmp / "chair.obj").string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("6 parts"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("leg_3"), std::string::npos) << r.out;
    EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(Cli, ConvertObjToGlbAndBack) {
    test::TempDir tmp;
    io::export_scene(test::make_chair_scene(), (tmp / "chair.obj").string());
    const auto a =
        test::run_partasm("-q convert " + test::shell_quote((tmp / "chair.obj").string()) + " " +
                          test::shell_quote((tmp / "chair.glb").string()));
    ASSERT_EQ(a.exit_code, 0) << a.err;
    EXPECT_TRUE(a.err.empty()) << a.err;
    const auto b =
        test::run_partasm("info --json " + test::shell_quote((tmp / "chair.glb").string()));
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_EQ(nlohmann::json::parse(b.out)["parts"].size(), 6u);
}

// convert and scramble print their summaries as JSON for scripts (--json), logs stay on stderr.
TEST(Cli, ConvertAndScrambleSummariesAsJson) {
    test::TempDir tmp;
    io::export_scene(test::make_chair_scene(), (tmp / "chair.obj").string());
    const auto c =
        test::run_partasm("convert --json " + test::shell_quote((tmp / "chair.obj").string()) +
                          " " + test::shell_quote((tmp / "chair.glb").string()));
    ASSERT_EQ(c.exit_code, 0) << c.err;
    const auto cj = nlohmann::json::parse(c.out);
    EXPECT_EQ(cj["parts"], 6);
    EXPECT_EQ(cj["output"], (tmp / "chair.glb").string());
    EXPECT_GT(cj["triangles"].get<int>(), 0);
    EXPECT_GT(cj["vertices"].get<int>(), 0);
    const std::string kit = test::shell_quote((tmp / "kit.glb").string());
    const auto s =
        test::run_partasm("scramble --json --seed 4 " +
                          test::shell_quote((tmp / "chair.glb").string()) + " -o " + kit);
    ASSERT_EQ(s.exit_code, 0) << s.err;
    const auto sj = nlohmann::json::parse(s.out);
    EXPECT_EQ(sj["parts"], 6);
    EXPECT_EQ(sj["seed"], 4);
    EXPECT_EQ(sj["rotated"], true);
    // Two things on standard output at once is refused before anything is written.
    const auto both = test::run_partasm("scramble --json --report - " +
                                        test::shell_quote((tmp / "chair.glb").string()) + " -o " +
                                        test::shell_quote((tmp / "kit2.glb").string()));
    EXPECT_EQ(both.exit_code, 1) << both.err;
    EXPECT_FALSE(fs::exists(tmp / "kit2.glb"));
}

TEST(Cli, ConvertSplitComponents) {
    test::TempDir tmp;
    // Merge all chair parts into one node; --split components recovers the 6 boxes.
    io::Scene chair = test::make_chair_scene();
    io::Scene one;
    one.materials = chair.materials;
    io::Part all;
    all.name = "chair";
    // Spread apart: the chair's boxes share corner positions and would weld into one component.
    for (std::size_t i = 0; i < chair.parts.size(); ++i) {
        Eigen::Matrix4d t = chair.parts[i].transform;
        t(0, 3) += 2.0 * static_cast<double>(i);
        io::append_part_mesh(all, chair.parts[i], t);
    }
    one.parts.push_back(all);
    io::export_scene(one, (tmp / "merged.glb").string());
    const auto r = test::run_partasm("convert --split components " +
                                     test::shell_quote((tmp / "merged.glb").string()) + " " +
                                     test::shell_quote((tmp / "split.glb").string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto info =
        test::run_partasm("info --json " + test::shell_quote((tmp / "split.glb").string()));
    EXPECT_EQ(nlohmann::json::parse(info.out)["parts"].size(), 6u);
}

}  // namespace
}  // namespace partasm
