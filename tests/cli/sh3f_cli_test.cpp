// Furniture libraries on the command line: info listing, LIB.sh3f#N as any command's input, bad
// input (exit 2, one line naming LIB.sh3f#N, no output), preprocess with split and attribution.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "tests/support/sh3f_fixture.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test::kRealFurniture;

std::string q(const fs::path& p) { return test::shell_quote(p.string()); }

class Sh3fCli : public ::testing::Test {
protected:
    void SetUp() override {
        lib_ = tmp_ / "Test.sh3f";
        test::write_sh3f_fixture(lib_);
    }
    test::TempDir tmp_;
    fs::path lib_;
};

TEST_F(Sh3fCli, InfoListsEntriesAsJson) {
    const auto r = test::run_partasm("info --json " + q(lib_));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["library"], "Test furniture");
    EXPECT_EQ(j["license"], "Public domain (test)");
    ASSERT_EQ(j["entries"].size(), 2u);
    const json& chair = j["entries"][0];
    for (const char* key : {"index", "id", "name", "catalog_category", "category", "parts",
                            "triangles", "width_m", "depth_m", "height_m", "creator", "license"})
        EXPECT_TRUE(chair.contains(key)) << key;
    EXPECT_EQ(chair["index"], 1);
    EXPECT_EQ(chair["category"], "chair");
    EXPECT_EQ(chair["parts"], 3);  // the pin is merged into the seat
    EXPECT_EQ(chair["triangles"], 48);
    EXPECT_DOUBLE_EQ(chair["height_m"].get<double>(), 0.9);
    EXPECT_EQ(chair["creator"], "Jane Doe");
    const auto text = test::run_partasm("info " + q(lib_));
    ASSERT_EQ(text.exit_code, 0) << text.err;
    EXPECT_NE(text.out.find("Oak chair"), std::string::npos) << text.out;
}

TEST_F(Sh3fCli, EntryIsAnInputOfEveryCommand) {
    const std::string entry = q(lib_.string() + "#1");
    const auto info = test::run_partasm("info --json " + entry);
    ASSERT_EQ(info.exit_code, 0) << info.err;
    const json j = json::parse(info.out);
    EXPECT_EQ(j["parts"].size(), 3u);
    EXPECT_NEAR(j["bounds"]["min"][1].get<double>(), 0.0, 1e-6);
    EXPECT_NEAR(j["bounds"]["max"][1].get<double>(), 0.9, 1e-5);
    EXPECT_EQ(j["source_metadata"]["creator"], "Jane Doe");

    const fs::path glb = tmp_ / "chair.glb";
    const auto conv = test::run_partasm("convert " + entry + " " + q(glb));
    ASSERT_EQ(conv.exit_code, 0) << conv.err;
    const auto v = test::run_shell("node " + q(fs::path(PARTASM_TOOLS_DIR) / "validate-gltf.js") +
                                   " " + q(glb));
    EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
    EXPECT_NE(v.out.find("\"errors\":0"), std::string::npos) << v.out;

    const auto kit =
        test::run_partasm("scramble " + entry + " -o " + q(tmp_ / "kit.glb") + " --seed 1");
    EXPECT_EQ(kit.exit_code, 0) << kit.err;
    const auto norm = test::run_partasm("normalize " + entry + " -o " + q(tmp_ / "norm.glb"));
    EXPECT_EQ(norm.exit_code, 0) << norm.err;
}

struct BadSh3f {
    std::string name;
    std::string catalog_from;  // replaced in the fixture catalog ...
    std::string catalog_to;    // ... by this
    int entry;
    std::string expected;
    friend void PrintTo(const BadSh3f& c, std::ostream* os) { *os << c.name; }
};

class Sh3fBadInput : public ::testing::TestWithParam<BadSh3f> {};

TEST_P(Sh3fBadInput, OneLineErrorExitTwoNoOutput) {
    const BadSh3f& c = GetParam();
    test::TempDir tmp;
    fs::create_directories(tmp / "in");
    const fs::path lib = tmp / "in" / "Bad.sh3f";
    if (c.name == "truncated") {
        test::write_sh3f_fixture(tmp / "in" / "Good.sh3f");
        const std::string bytes = test::read_text(tmp / "in" / "Good.sh3f");
        test::write_text(lib, bytes.substr(0, bytes.size() * 2 / 3));
    } else {
        std::string cat = test::sh3f_fixture_catalog();
        if (!c.catalog_from.empty())
            cat.replace(cat.find(c.catalog_from), c.catalog_from.size(), c.catalog_to);
        test::write_zip(lib, test::sh3f_fixture_members(cat));
    }
    const std::string address = lib.string() + "#" + std::to_string(c.entry);
    const fs::path out = tmp / "out.glb";
    const auto r = test::run_partasm("convert " + test::shell_quote(address) + " " + q(out));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.rfind("partasm: error: " + address + ": ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
    for (const auto& e : fs::directory_iterator(tmp.path()))
        EXPECT_TRUE(e.path().filename() == "in") << "left behind: " << e.path();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, Sh3fBadInput,
    ::testing::Values(
        BadSh3f{"truncated", "", "", 1, "ZIP"},
        BadSh3f{"missing_model", "/test/lamp.obj", "/test/none.obj", 2, "not in the archive"},
        BadSh3f{"dotdot", "/test/lamp.obj", "/test/../../x.obj", 2, "leaves the archive"},
        BadSh3f{"absolute", "/test/lamp.obj", "C:/x.obj", 2, "leaves the archive"},
        BadSh3f{"no_such_entry", "", "", 5, "no entry 5"},
        BadSh3f{"rotation", "1 0 0 0 0 1 0 -1 0", "1 0 0 nope", 2, "malformed modelRotation"},
        BadSh3f{"size", "depth#1=40", "depth#1=0", 1, "not a positive size"}),
    [](const ::testing::TestParamInfo<BadSh3f>& i) { return i.param.name; });

TEST_F(Sh3fCli, PreprocessRecordsSplitAttributionAndFailures) {
    // A second library whose lamp is broken: its failure is recorded and the run goes on.
    std::string cat = test::sh3f_fixture_catalog();
    cat.replace(cat.find("1 0 0 0 0 1 0 -1 0"), 18, "1 0 0");
    for (const char* id : {"Test#chair", "Test#lamp"}) cat.replace(cat.find(id), 4, "Other");
    const fs::path other = tmp_ / "Other.sh3f";
    test::write_zip(other, test::sh3f_fixture_members(cat));
    const fs::path data = tmp_ / "data";
    const auto r = test::run_partasm("-q preprocess " + q(lib_) + " " + q(other) + " --out-dir " +
                                         q(data) + " -n 64 --progress none",
                                     300);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::Manifest m = io::read_manifest((data / "manifest.json").string());
    ASSERT_EQ(m.shapes.size(), 3u);
    EXPECT_EQ(m.failure_count, 1u);
    EXPECT_EQ(m.shapes[0].id, "Test/chair");
    EXPECT_EQ(m.shapes[0].category, "chair");
    EXPECT_EQ(m.shapes[0].split, io::split_for_shape_id("Test#chair"));
    EXPECT_EQ(m.shapes[0].source, lib_.string() + "#1");
    EXPECT_EQ(m.shapes[0].attribution.library, "Test.sh3f");
    EXPECT_EQ(m.shapes[0].attribution.entry, 1);
    EXPECT_EQ(m.shapes[0].attribution.entry_id, "Test#chair");
    EXPECT_EQ(m.shapes[0].attribution.creator, "Jane Doe");
    EXPECT_EQ(m.shapes[0].attribution.license, "Public domain (test)");
    EXPECT_EQ(m.shapes[2].id, "Other/chair");
    const std::string failures = test::read_text(data / "failures.jsonl");
    const json f = json::parse(failures.substr(0, failures.find('\n')));
    EXPECT_EQ(f["file"], other.string() + "#2");
    EXPECT_NE(f["reason"].get<std::string>().find("malformed modelRotation"), std::string::npos)
        << failures;
}

TEST(Sh3fCliReal, InfoListsBlendSwapCc0AndAChairConvertsToValidGlb) {
    const fs::path file = fs::path(kRealFurniture) / "BlendSwap-CC-0.sh3f";
    if (!fs::exists(file)) GTEST_SKIP() << file << " absent (scripts/install-deps.sh --data)";
    const auto r = test::run_partasm("info --json " + q(file), 600);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out);
    std::size_t attributed = 0;
    for (const json& e : j["entries"])
        attributed += !e["creator"].get<std::string>().empty() && !e.contains("error");
    EXPECT_GE(attributed, 150u);

    // The first multi-part chair converts to a valid GLB standing on y = 0, 0.4 to 1.6 m high.
    int chair = 0;
    for (const json& e : j["entries"])
        if (e["category"] == "chair" && !e["parts"].is_null() && e["parts"].get<int>() >= 2) {
            chair = e["index"].get<int>();
            break;
        }
    ASSERT_GT(chair, 0);
    test::TempDir tmp;
    const std::string entry = file.string() + "#" + std::to_string(chair);
    const fs::path glb = tmp / "chair.glb";
    const auto conv = test::run_partasm("convert " + test::shell_quote(entry) + " " + q(glb));
    ASSERT_EQ(conv.exit_code, 0) << conv.err;
    const auto v = test::run_shell("node " + q(fs::path(PARTASM_TOOLS_DIR) / "validate-gltf.js") +
                                   " " + q(glb));
    EXPECT_NE(v.out.find("\"errors\":0"), std::string::npos) << v.out << v.err;
    const auto info = test::run_partasm("info --json " + q(glb));
    ASSERT_EQ(info.exit_code, 0) << info.err;
    const json g = json::parse(info.out);
    EXPECT_GE(g["parts"].size(), 2u);
    EXPECT_NEAR(g["bounds"]["min"][1].get<double>(), 0.0, 1e-5);
    const double h = g["bounds"]["max"][1].get<double>();
    EXPECT_GE(h, 0.4);
    EXPECT_LE(h, 1.6);
}

}  // namespace
}  // namespace partasm
