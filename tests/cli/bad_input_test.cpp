// Bad input: exit code 2, one line "partasm: error: <file>: <what>", no crash, no hang, and no
// output file (not even a partial one).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/export.h"
#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

struct BadCase {
    std::string name;      // test name
    std::string file;      // file name inside the temp dir
    std::string expected;  // substring of the error
    friend void PrintTo(const BadCase& c, std::ostream* os) { *os << c.file; }
};

class BadInput : public ::testing::TestWithParam<BadCase> {
protected:
    void SetUp() override {
        const fs::path dir = tmp_.path() / "in";
        fs::create_directories(dir);
        const io::Scene chair = test::make_chair_scene();
        io::export_scene(chair, (dir / "good.glb").string());
        const std::string glb = test::read_text(dir / "good.glb");
        std::string garbage;
        for (int i = 0; i < 4096; ++i) garbage += static_cast<char>((i * 7919 + 13) % 251);
        const std::string tri_obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

        test::write_text(dir / "empty.glb", "");
        test::write_text(dir / "garbage.glb", garbage);
        test::write_text(dir / "garbage.obj", garbage);
        test::write_text(dir / "garbage.fbx", garbage);
        test::write_text(dir / "garbage.gltf", garbage);
        test::write_text(dir / "garbage.stl", garbage);
        test::write_text(dir / "garbage.ply", "ply\nformat ascii 1.0\n" + garbage);
        test::write_text(dir / "truncated.glb", glb.substr(0, glb.size() / 2));
        test::write_text(dir / "truncated_header.glb", glb.substr(0, 10));
        test::write_text(dir / "nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        test::write_text(dir / "inf.obj", "v 0 0 0\nv 1 -inf 0\nv 0 1 0\nf 1 2 3\n");
        test::write_text(dir / "no_triangles.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n");
        test::write_text(dir / "escaping_mtl.obj", "mtllib ../../etc/passwd\n" + tri_obj);
        std::string big = "o big\n";
        for (int i = 0; i < 30; ++i)
            big += "v " + std::to_string(i) + " 0 0\nv " + std::to_string(i) + " 1 0\nv " +
                   std::to_string(i) + " 0 1\n";
        for (int i = 0; i < 30; ++i)
            big += "f " + std::to_string(3 * i + 1) + " " + std::to_string(3 * i + 2) + " " +
                   std::to_string(3 * i + 3) + "\n";
        test::write_text(dir / "too_many_triangles.obj", big);
        const std::string gltf_head =
            R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":")";
        test::write_text(dir / "buffer_parent.gltf", gltf_head + R"(../../etc/passwd"}]})");
        test::write_text(dir / "buffer_absolute.gltf", gltf_head + R"(/etc/passwd"}]})");
        test::write_text(dir / "buffer_scheme.gltf", gltf_head + R"(file:///etc/passwd"}]})");
        test::write_text(dir / "image_parent.gltf",
                         R"({"asset":{"version":"2.0"},"images":[{"uri":"../../etc/passwd"}]})");
        test::write_text(dir / "buffer_missing.gltf", gltf_head + R"(nothere.bin"}]})");
    }
    test::TempDir tmp_;
};

TEST_P(BadInput, OneLineErrorExitTwoNoOutput) {
    const BadCase& c = GetParam();
    const fs::path in = tmp_.path() / "in" / c.file;
    const fs::path out = tmp_.path() / "out.glb";
    std::string extra;
    if (c.name == "too_many_triangles") extra = " --max-triangles 20";
    const auto r = test::run_partasm(
        "convert " + test::shell_quote(in.string()) + " " + test::shell_quote(out.string()) + extra,
        60);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    const std::string prefix = "partasm: error: " + in.string() + ":";
    EXPECT_EQ(r.err.rfind(prefix, 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
    for (const auto& e : fs::directory_iterator(tmp_.path()))
        EXPECT_TRUE(e.path().filename() == "in") << "left behind: " << e.path();
}

INSTANTIATE_TEST_SUITE_P(
    Files, BadInput,
    ::testing::Values(
        BadCase{"empty", "empty.glb", "empty file"},
        BadCase{"garbage_glb", "garbage.glb", "not a GLB"},
        BadCase{"garbage_obj", "garbage.obj", ""}, BadCase{"garbage_fbx", "garbage.fbx", ""},
        BadCase{"garbage_gltf", "garbage.gltf", "not valid glTF JSON"},
        BadCase{"garbage_stl", "garbage.stl", ""}, BadCase{"garbage_ply", "garbage.ply", ""},
        BadCase{"truncated", "truncated.glb", "truncated GLB"},
        BadCase{"truncated_header", "truncated_header.glb", "truncated GLB"},
        BadCase{"nan", "nan.obj", "non-finite"}, BadCase{"inf", "inf.obj", "non-finite"},
        BadCase{"no_triangles", "no_triangles.obj", "no triangles"},
        BadCase{"escaping_mtl", "escaping_mtl.obj", "outside the input's folder"},
        BadCase{"too_many_triangles", "too_many_triangles.obj", "over the limit of 20"},
        BadCase{"buffer_parent", "buffer_parent.gltf", "outside the input's folder"},
        BadCase{"buffer_absolute", "buffer_absolute.gltf", "absolute path"},
        BadCase{"buffer_scheme", "buffer_scheme.gltf", "scheme"},
        BadCase{"image_parent", "image_parent.gltf", "outside the input's folder"},
        BadCase{"buffer_missing", "buffer_missing.gltf", "cannot be read"}),
    [](const ::testing::TestParamInfo<BadCase>& i) { return i.param.name; });

TEST(BadInputCli, MissingFileIsExitTwo) {
    const auto r = test::run_partasm("info /nonexistent/chair.glb");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "partasm: error: /nonexistent/chair.glb: no such file or folder\n");
}

TEST(BadInputCli, UnwritableOutputIsExitFour) {
    test::TempDir tmp;
    io::export_scene(test::make_chair_scene(), (tmp / "c.glb").string());
    const auto r = test::run_partasm("convert " + test::shell_quote((tmp / "c.glb").string()) +
                                     " /nonexistent/dir/out.glb");
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_EQ(r.err.rfind("partasm: error: /nonexistent/dir/out.glb:", 0), 0u) << r.err;
}

TEST(BadInputCli, UsageErrorsAreExitOne) {
    EXPECT_EQ(test::run_partasm("").exit_code, 1);
    EXPECT_EQ(test::run_partasm("convert").exit_code, 1);
    EXPECT_EQ(test::run_partasm("frobnicate").exit_code, 1);
    EXPECT_EQ(test::run_partasm("convert a.glb b.xyz").exit_code, 1);
    EXPECT_EQ(test::run_partasm("info --split faces x.glb").exit_code, 1);
}

TEST(BadInputCli, UnknownCommandsGetTheNearestOneAndOptionErrorsTheirHelp) {
    auto r = test::run_partasm("assembel kit.glb");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.err,
              "partasm: error: unknown command 'assembel'; did you mean 'assemble'? (see partasm "
              "--help)\n");
    r = test::run_partasm("frobnicate");
    EXPECT_EQ(r.err, "partasm: error: unknown command 'frobnicate' (see partasm --help)\n");
    r = test::run_partasm("convert a.glb b.glb --bogus");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("--bogus"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("(see partasm convert --help)\n"), std::string::npos) << r.err;
}

TEST(BadInputCli, ADashReportGoesToStandardOutput) {
    test::TempDir tmp;
    io::export_scene(test::make_chair_scene(), (tmp / "c.glb").string());
    const auto r =
        test::run_partasm("-q scramble " + test::shell_quote((tmp / "c.glb").string()) + " -o " +
                          test::shell_quote((tmp / "k.glb").string()) + " --report -");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["parts"].size(), 6u) << r.out;
    EXPECT_FALSE(fs::exists(fs::current_path() / "-"));
}

TEST(BadInputCli, NonUtf8GarbageAmongGoodInputsIsRecordedAndTheBatchGoesOn) {
    // A .gltf of random bytes (not UTF-8) used to end preprocess with exit 3 and
    // "[json.exception.type_error.316] invalid UTF-8 byte": no manifest, no failures.jsonl.
    test::TempDir tmp;
    fs::create_directories(tmp / "in");
    io::export_scene(test::make_chair_scene(), (tmp / "in" / "chair.glb").string());
    std::string garbage;
    for (int i = 0; i < 512; ++i) garbage += static_cast<char>(0x80 + (i * 37) % 128);
    test::write_text(tmp / "in" / "garbage.gltf", garbage);
    const auto r =
        test::run_partasm("-q preprocess " + test::shell_quote((tmp / "in").string()) + " --out-dir " +
                          test::shell_quote((tmp / "data").string()) + " -n 64 --progress none");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(tmp / "data" / "manifest.json")) << r.err;
    const std::string failures = test::read_text(tmp / "data" / "failures.jsonl");
    EXPECT_NE(failures.find("garbage.gltf"), std::string::npos) << failures;
    EXPECT_EQ(failures.find('\n'), failures.size() - 1) << "one record: " << failures;
}

}  // namespace
}  // namespace partasm
