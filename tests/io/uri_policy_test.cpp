#include "io/uri_policy.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "io/error.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

TEST(UriPolicy, AcceptsPathsInsideTheFolder) {
    test::TempDir tmp;
    const std::string file = (tmp / "m.gltf").string();
    EXPECT_EQ(io::resolve_reference(file, "a.bin", "buffer"), (tmp / "a.bin").string());
    EXPECT_EQ(io::resolve_reference(file, "tex/wood%20grain.png", "image"),
              (tmp / "tex" / "wood grain.png").string());
    EXPECT_EQ(io::resolve_reference(file, "tex/../a.bin", "buffer"), (tmp / "a.bin").string());
}

TEST(UriPolicy, RefusesEverythingElse) {
    test::TempDir tmp;
    const std::string file = (tmp / "m.gltf").string();
    for (const char* uri :
         {"../a.bin", "../../etc/passwd", "/etc/passwd", "file:///etc/passwd",
          "http://example.com/a.bin", "C:/a.bin", "%2e%2e/a.bin", "a\\..\\..\\b", ""}) {
        try {
            io::resolve_reference(file, uri, "buffer");
            ADD_FAILURE() << "accepted " << uri;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::input) << uri;
            EXPECT_NE(std::string(e.what()).find("refused"), std::string::npos) << e.what();
        }
    }
}

TEST(UriPolicy, RefusesSymlinkLeadingOutside) {
    test::TempDir tmp;
    fs::create_directories(tmp / "model");
    fs::create_directory_symlink("/etc", tmp / "model" / "link");
    EXPECT_THROW(
        io::resolve_reference((tmp / "model" / "m.gltf").string(), "link/passwd", "buffer"), Error);
}

TEST(UriPolicy, DataUris) {
    EXPECT_TRUE(io::is_data_uri("data:application/octet-stream;base64,AAAA"));
    EXPECT_FALSE(io::is_data_uri("a.bin"));
}

}  // namespace
}  // namespace partasm
