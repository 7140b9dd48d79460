// partasm render / partasm diff end to end.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/export.h"
#include "io/image.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

using test::run_partasm;
using test::shell_quote;

std::string write_box_glb(const test::TempDir& dir, const std::string& name, float height) {
    io::Scene s;
    io::Part p;
    p.name = "box";
    p.mesh.positions.resize(8, 3);
    for (int i = 0; i < 8; ++i)
        p.mesh.positions.row(i) << ((i & 1) ? 1.0f : 0.0f), ((i & 2) ? height : 0.0f),
            ((i & 4) ? 1.0f : 0.0f);
    p.mesh.triangles.resize(12, 3);
    p.mesh.triangles << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0,
        4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
    s.parts.push_back(p);
    const std::string path = (dir / name).string();
    io::export_scene(s, path);
    return path;
}

TEST(RenderCli, WritesOnePngOfTheDefaultSize) {
    test::TempDir dir;
    const std::string glb = write_box_glb(dir, "box.glb", 2.0f);
    const std::string out = (dir / "box.png").string();
    const auto r = run_partasm("render " + shell_quote(glb) + " -o " + shell_quote(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::Image img = io::read_png(out);
    EXPECT_EQ(img.width, 512);
    EXPECT_EQ(img.height, 512);
}

TEST(RenderCli, ViewsAndSeveralFilesGiveContactSheets) {
    test::TempDir dir;
    const std::string a = write_box_glb(dir, "a.glb", 1.0f), b = write_box_glb(dir, "b.glb", 3.0f);
    const std::string sheet = (dir / "views.png").string();
    auto r =
        run_partasm("render " + shell_quote(a) + " -o " + shell_quote(sheet) +
                    " --views iso,front,side,top --size 64 --outline --background transparent");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(io::read_png(sheet).width, 2 * (64 + 8) + 8);
    const std::string models = (dir / "models.png").string();
    r = run_partasm("render " + shell_quote(a) + " " + shell_quote(b) + " -o " +
                    shell_quote(models) + " --size 64 --columns 1");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::Image m = io::read_png(models);
    EXPECT_EQ(m.width, 64 + 16);
    EXPECT_EQ(m.height, 2 * (64 + 14 + 8) + 8);
}

TEST(RenderCli, SheetGoesOnPastAFailingFileAndReportsIt) {
    test::TempDir dir;
    const std::string a = write_box_glb(dir, "a.glb", 1.0f);
    const std::string missing = (dir / "missing.glb").string();
    const std::string sheet = (dir / "sheet.png").string();
    auto r = run_partasm("render " + shell_quote(a) + " " + shell_quote(missing) + " -o " +
                         shell_quote(sheet) + " --size 64 --columns 2");
    EXPECT_EQ(r.exit_code, 2) << r.err;  // the missing file's error kind (input)
    EXPECT_NE(r.err.find("missing.glb"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("1 of 2 files failed"), std::string::npos) << r.err;
    EXPECT_EQ(io::read_png(sheet).width, 2 * (64 + 8) + 8);
    // Every file failing: an error and no sheet.
    const std::string none = (dir / "none.png").string();
    r = run_partasm("render " + shell_quote(missing) + " " + shell_quote(missing) + " -o " +
                    shell_quote(none));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_FALSE(std::filesystem::exists(none));
}

TEST(RenderCli, NoEglDisplayIsAClearErrorNotACrash) {
    // libglvnd finds no EGL vendor at all: no device, no surfaceless platform.
    test::TempDir dir;
    const std::string a = write_box_glb(dir, "a.glb", 1.0f);
    const std::string out = (dir / "x.png").string();
    const auto r = test::run_shell(
        "__EGL_VENDOR_LIBRARY_FILENAMES=" + shell_quote((dir / "none.json").string()) + " " +
        shell_quote(test::executable()) + " render " + shell_quote(a) + " -o " + shell_quote(out));
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find("EGL: no display could be opened"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(RenderCli, BadOptionsAndDevicesAreUsageErrors) {
    test::TempDir dir;
    const std::string a = write_box_glb(dir, "a.glb", 1.0f);
    const std::string out = (dir / "x.png").string();
    auto r =
        run_partasm("render " + shell_quote(a) + " -o " + shell_quote(out) + " --egl-device 99");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("EGL device 99 does not exist"), std::string::npos) << r.err;
    r = run_partasm("render " + shell_quote(a) + " -o " + shell_quote(out) + " --views back");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("unknown view 'back'"), std::string::npos) << r.err;
    r = run_partasm("render " + shell_quote((dir / "missing.glb").string()) + " -o " +
                    shell_quote(out));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    // The import flags every model-reading command shares.
    r = run_partasm("render " + shell_quote(a) + " -o " + shell_quote(out) + " --split faces");
    EXPECT_EQ(r.exit_code, 1) << r.err;
    r = run_partasm("render " + shell_quote(a) + " -o " + shell_quote(out) + " --max-triangles 5");
    EXPECT_EQ(r.exit_code, 2) << r.err;  // the box has 12 triangles
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(DiffCli, ExitCodesFollowThePsnrTolerance) {
    test::TempDir dir;
    io::Image a(20, 10, {100, 100, 100, 255});
    io::Image b = a;
    b.at(0, 0)[0] = 110;  // MSE = 100 / 800, PSNR 57.1 dB
    const std::string pa = (dir / "a.png").string(), pb = (dir / "b.png").string();
    io::write_png(a, pa);
    io::write_png(b, pb);
    auto r = run_partasm("diff " + shell_quote(pa) + " " + shell_quote(pa));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("psnr: inf"), std::string::npos) << r.out;
    r = run_partasm("diff " + shell_quote(pa) + " " + shell_quote(pb));
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("psnr: 57.1"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("max_abs_diff: 10"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("differing_pixels: 1 of 200"), std::string::npos) << r.out;
    const std::string pd = (dir / "d.png").string();
    r = run_partasm("diff " + shell_quote(pa) + " " + shell_quote(pb) + " --psnr 60 -o " +
                    shell_quote(pd));
    EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
    EXPECT_EQ(io::read_png(pd).width, 20);
    r = run_partasm("diff " + shell_quote(pa) + " " + shell_quote(pb) + " --json");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("\"within_tolerance\": true"), std::string::npos) << r.out;
}

TEST(DiffCli, SizeMismatchAndUnsupportedFiles) {
    test::TempDir dir;
    const std::string pa = (dir / "a.png").string(), pb = (dir / "b.png").string();
    io::write_png(io::Image(4, 4, {0, 0, 0, 255}), pa);
    io::write_png(io::Image(5, 4, {0, 0, 0, 255}), pb);
    auto r = run_partasm("diff " + shell_quote(pa) + " " + shell_quote(pb));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.out.find("sizes differ"), std::string::npos) << r.out;
    test::write_text(dir / "x.txt", "x");
    r = run_partasm("diff " + shell_quote((dir / "x.txt").string()) + " " +
                    shell_quote((dir / "x.txt").string()));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("give two images"), std::string::npos) << r.err;
    // A model that does not parse is an input error (exit 2), not a difference.
    test::write_text(dir / "x.glb", "x");
    r = run_partasm("diff " + shell_quote((dir / "x.glb").string()) + " " +
                    shell_quote((dir / "x.glb").string()));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    r = run_partasm("diff " + shell_quote((dir / "nope.png").string()) + " " + shell_quote(pa));
    EXPECT_EQ(r.exit_code, 2) << r.err;
}

}  // namespace
}  // namespace partasm
