// scripts/make-templates.sh (`make templates`): the one command that regenerates the bundled
// template library, run end to end on a tiny synth set into a temporary folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

TEST(MakeTemplatesScript, BuildsALibraryWhoseOtherTemplatesAreRequestOnly) {
    test::TempDir dir;
    const fs::path build = fs::path(test::executable()).parent_path();
    // A corpus of every category made before entries outside ours were "other" is made again.
    fs::create_directories(dir / "work" / "corpus-all");
    test::write_text(dir / "work" / "corpus-all" / "manifest.json",
                     "{\n  \"version\": 2,\n  \"config\": {\n    \"category\": \"\"\n  },\n"
                     "  \"shapes\": [\n    {\n      \"category\": \"\"\n    },\n    {\n"
                     "      \"category\": \"\"\n    }\n  ]\n}\n");
    // The synth set stands in for the real corpus (FURNITURE): any input preprocess takes.
    const std::string cmd =
        "SYNTH_COUNT=2 THREADS=1 FURNITURE=" +
        test::shell_quote((dir / "work" / "synth").string()) +
        " DEST=" + test::shell_quote((dir / "lib").string()) + " bash " +
        test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/scripts/make-templates.sh") + " " +
        test::shell_quote(build.string()) + " " + test::shell_quote((dir / "work").string());
    const test::RunResult r = test::run_shell(cmd, 600);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("preprocess the real corpus"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--all-categories"), std::string::npos) << r.err;
    const auto corpus =
        nlohmann::json::parse(test::read_text(dir / "work" / "corpus-all" / "manifest.json"));
    EXPECT_EQ(corpus["config"]["all_categories"], true);
    EXPECT_GT(corpus["shapes"].size(), 2u);

    const auto info = nlohmann::json::parse(test::read_text(dir / "lib" / "model.json"));
    EXPECT_EQ(info["format"], "partasm-templates");
    EXPECT_EQ(info["options"]["request_only"], nlohmann::json::array({"other"}));
    EXPECT_EQ(info["options"]["request_only_cost"], 0.3);
    // Both sources: the synth data's train split and the corpus's.
    ASSERT_EQ(info["dataset"]["sources"].size(), 2u);
    EXPECT_EQ(info["dataset"]["sources"][1]["path"], (dir / "work" / "corpus-all").string());
    EXPECT_GT(info["templates"].size(), 0u);

    // Run again: the data is reused, the library is the same.
    const std::string before = test::read_text(dir / "lib" / "templates.safetensors");
    const test::RunResult again = test::run_shell(cmd, 600);
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(again.err.find("preprocess the real corpus"), std::string::npos) << again.err;
    EXPECT_EQ(test::read_text(dir / "lib" / "templates.safetensors"), before);
}

}  // namespace
}  // namespace partasm
