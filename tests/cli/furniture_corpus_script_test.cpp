// scripts/furniture-corpus.py: the attribution list of the Sweet Home 3D corpus, which has to
// travel with every data set and model made from it (docs/furniture-attribution.md).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

using test::kRealFurniture;

// The list in docs/ is the one the script makes from the installed corpus: every entry of every
// library (those outside our six categories too, which `preprocess --all-categories` and the
// bundled library's request-only templates use), none left out and none stale.
TEST(FurnitureCorpusScript, ShippedAttributionListIsWhatTheCorpusGives) {
    if (!fs::exists(kRealFurniture))
        GTEST_SKIP() << kRealFurniture << " absent (scripts/install-deps.sh --data)";
    // The list also covers the application's own catalog (sweethome3d.jar), found where the
    // script looks for it.
    if (!fs::exists("/usr/share/sweethome3d/sweethome3d.jar") &&
        !fs::exists("/usr/local/share/partasm/sweethome3d/sweethome3d.jar"))
        GTEST_SKIP() << "sweethome3d.jar absent (scripts/install-deps.sh --data)";
    test::TempDir dir;
    const fs::path out = dir / "attribution.md";
    const std::string src = PARTASM_SOURCE_DIR;
    const test::RunResult r =
        test::run_shell("python3 " + test::shell_quote(src + "/scripts/furniture-corpus.py") + " " +
                            test::shell_quote(test::executable()) + " --attribution " +
                            test::shell_quote(out.string()) + " --stats " +
                            test::shell_quote((dir / "stats.md").string()),
                        600);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string made = test::read_text(out);
    EXPECT_NE(made.find("| other |"), std::string::npos);
    EXPECT_EQ(made, test::read_text(fs::path(src) / "docs" / "furniture-attribution.md"))
        << "docs/furniture-attribution.md is stale: run scripts/furniture-corpus.py "
           "build/partasm";
}

}  // namespace
}  // namespace partasm
