// bench/run_all.sh (`make bench`): one cheap job end to end into a copy of docs/benchmarks.md;
// the script rewrites only its own section, and records the CPU and the command.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

int count(const std::string& text, const std::string& what) {
    int n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
        ++n;
    return n;
}

TEST(BenchRunAll, RewritesOnlyItsOwnSectionAndRecordsTheCpu) {
    const fs::path build = fs::path(test::executable()).parent_path();
    if (!fs::exists(build / "bench" / "assemble_bench"))
        GTEST_SKIP() << "benchmarks not built (PARTASM_BUILD_BENCH)";
    test::TempDir dir;
    const std::string head = "# Benchmarks\n\nHand-written figures.\n";
    test::write_text(dir / "doc.md", head);
    const std::string cmd =
        "JOBS='assemble' DOC=" + test::shell_quote((dir / "doc.md").string()) + " bash " +
        test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/bench/run_all.sh") + " " +
        test::shell_quote(build.string()) + " " + test::shell_quote((dir / "out").string());
    for (int round = 0; round < 2; ++round) {
        const test::RunResult r = test::run_shell(cmd, 300);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const std::string doc = test::read_text(dir / "doc.md");
        EXPECT_EQ(doc.substr(0, head.size()), head) << "the hand-written part stays";
        EXPECT_EQ(count(doc, "<!-- make bench: begin"), 1)
            << doc;  // replaced, not appended, the second time
        EXPECT_EQ(count(doc, "<!-- make bench: end -->"), 1);
        EXPECT_NE(doc.find("== cpu: "), std::string::npos);
        EXPECT_NE(doc.find("SIMD:"), std::string::npos);
        EXPECT_NE(doc.find("### assemble"), std::string::npos);
        EXPECT_NE(doc.find("BM_AssembleKit20"), std::string::npos) << doc;
        EXPECT_NE(doc.find("load average before"), std::string::npos);
        EXPECT_EQ(doc.find("### synth"), std::string::npos) << "only the job asked for";
    }
}

}  // namespace
}  // namespace partasm
