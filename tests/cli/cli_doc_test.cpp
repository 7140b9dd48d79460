// docs/cli.md is generated from the CLI declarations; this fails when the two drift apart.
#include <gtest/gtest.h>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

TEST(CliDoc, MatchesHelpOutput) {
    const std::string src = PARTASM_SOURCE_DIR;
    const auto r = test::run_shell("bash " + test::shell_quote(src + "/scripts/gen-cli-doc.sh") +
                                   " " + test::shell_quote(test::executable()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string doc = test::read_text(src + "/docs/cli.md");
    EXPECT_EQ(doc, r.out) << "docs/cli.md is stale: run `make docs` (scripts/gen-cli-doc.sh "
                             "build/partasm > docs/cli.md)";
}

}  // namespace
}  // namespace partasm
