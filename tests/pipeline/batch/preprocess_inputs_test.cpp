// Finding the shapes of `partasm preprocess` in furniture libraries
// (pipeline/batch/preprocess_inputs.h).
#include "pipeline/batch/preprocess_inputs.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "io/dataset.h"
#include "tests/support/sh3f_fixture.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

TEST(DiscoverInputs, LibraryInAFolderGivesOneShapePerEntry) {
    test::TempDir tmp;
    fs::create_directories(tmp / "furniture");
    test::write_sh3f_fixture(tmp / "furniture" / "Test.sh3f");
    // From the folder above: the library's folder name must not become the category.
    const auto items = pipeline::discover_inputs({tmp.path().string()});
    ASSERT_EQ(items.size(), 2u);
    const std::string lib = (tmp / "furniture" / "Test.sh3f").string();
    EXPECT_EQ(items[0].path, lib + "#1");
    EXPECT_EQ(items[0].id, "Test/chair");
    EXPECT_EQ(items[0].category, "chair");
    EXPECT_EQ(items[0].split, io::split_for_shape_id("Test#chair"));
    EXPECT_EQ(items[0].attribution.library, "Test.sh3f");
    EXPECT_EQ(items[0].attribution.entry, 1);
    EXPECT_EQ(items[0].attribution.creator, "Jane Doe");
    EXPECT_EQ(items[1].id, "Test/lamp");
    EXPECT_EQ(items[1].category, "lamp");
}

TEST(DiscoverInputs, EntriesOutsideOurCategoriesNeedAllCategories) {
    test::TempDir tmp;
    std::string cat = test::sh3f_fixture_catalog();
    cat.replace(cat.find("name#1=Oak chair"), 16, "name#1=Radiator");
    test::write_zip(tmp / "Lib.sh3f", test::sh3f_fixture_members(cat));
    EXPECT_EQ(pipeline::discover_inputs({(tmp / "Lib.sh3f").string()}).size(), 1u);
    pipeline::DiscoverOptions all;
    all.all_categories = true;
    const auto items = pipeline::discover_inputs({(tmp / "Lib.sh3f").string()}, all);
    ASSERT_EQ(items.size(), 2u);
    EXPECT_EQ(items[0].category, "other");  // io::kOtherCategory
    EXPECT_EQ(items[1].category, "lamp");
    // An entry named on its own is kept whatever its category.
    EXPECT_EQ(pipeline::discover_inputs({(tmp / "Lib.sh3f").string() + "#1"}).size(), 1u);
}

TEST(DiscoverInputs, ListFileNamesEntriesAndKeepsComments) {
    test::TempDir tmp;
    test::write_sh3f_fixture(tmp / "Test.sh3f");
    test::write_text(tmp / "list.txt",
                     "# a comment\nTest.sh3f#2\tstorage   # trailing comment\nTest.sh3f#1\n");
    const auto items = pipeline::discover_inputs({(tmp / "list.txt").string()});
    ASSERT_EQ(items.size(), 2u);
    EXPECT_EQ(items[0].path, (tmp / "Test.sh3f").string() + "#2");
    EXPECT_EQ(items[0].id, "Test/lamp");
    EXPECT_EQ(items[0].category, "storage");  // the list's column
    EXPECT_EQ(items[1].id, "Test/chair");
    EXPECT_EQ(items[1].category, "chair");
}

TEST(DiscoverInputs, UnreadableLibraryStaysOneItemThatFailsLater) {
    test::TempDir tmp;
    test::write_text(tmp / "Broken.sh3f", "not a zip");
    const auto items = pipeline::discover_inputs({(tmp / "Broken.sh3f").string()});
    ASSERT_EQ(items.size(), 1u);
    EXPECT_EQ(items[0].path, (tmp / "Broken.sh3f").string());
}

}  // namespace
}  // namespace partasm
