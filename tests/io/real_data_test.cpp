// Every model of ../shared/data/real/index.json imports with its listed part counts.
// Skips when ../shared is absent: the repository is self-contained.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/import.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

TEST(RealData, EveryIndexedModelImportsWithItsPartCounts) {
    const fs::path root = test::shared_dir() / "data" / "real";
    if (!fs::exists(root / "index.json")) GTEST_SKIP() << "no " << root << " (../shared absent)";
    const auto index = nlohmann::json::parse(test::read_text(root / "index.json"));
    int checked = 0;
    for (const auto& m : index["models"]) {
        const std::string path = (root / m["path"].get<std::string>()).string();
        SCOPED_TRACE(path);
        io::ImportOptions o;
        o.split = io::SplitPolicy::node;
        const io::Scene by_node = io::import_scene(path, o);
        EXPECT_EQ(by_node.parts.size(), m["parts_by_node"].get<std::size_t>());
        EXPECT_EQ(by_node.triangle_count(), m["triangles"].get<std::size_t>());
        o.split = io::SplitPolicy::mesh;
        EXPECT_EQ(io::import_scene(path, o).parts.size(), m["parts_by_mesh"].get<std::size_t>());
        ++checked;
    }
    EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace partasm
