#include "pipeline/render/contact_sheet.h"

#include <gtest/gtest.h>

#include "io/error.h"
#include "io/export.h"
#include "tests/pipeline/render_fixtures.h"
#include "tests/support/test_support.h"

namespace partasm::pipeline {
namespace {

std::size_t dark_pixels(const io::Image& img, int x0, int y0, int x1, int y1) {
    std::size_t n = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            if (img.at(x, y)[0] < 128 && img.at(x, y)[3] > 0) ++n;
    return n;
}

TEST(ContactSheet, GridLayoutAndCaptions) {
    std::vector<SheetCell> cells;
    for (int i = 0; i < 5; ++i) cells.push_back({io::Image(64, 48, {200, 200, 255, 255}), "cell"});
    ContactSheetOptions o;
    o.padding = 4;
    const io::Image sheet = compose_contact_sheet(cells, o);
    // ceil(sqrt(5)) = 3 columns, 2 rows; caption line 12 px + 2 px.
    EXPECT_EQ(sheet.width, 3 * (64 + 4) + 4);
    EXPECT_EQ(sheet.height, 2 * (48 + 14 + 4) + 4);
    // First cell's image at (4, 4); its caption below it is drawn in dark pixels.
    EXPECT_EQ(sheet.at(4, 4)[2], 255);
    EXPECT_EQ(sheet.at(4, 4)[0], 200);
    EXPECT_GT(dark_pixels(sheet, 4, 4 + 48, 4 + 64, 4 + 48 + 14), 10u);
    // The empty sixth slot stays background.
    EXPECT_EQ(dark_pixels(sheet, 4 + 2 * 68, 4 + 66, 4 + 2 * 68 + 64, 4 + 66 + 62), 0u);

    o.captions = false;
    o.columns = 5;
    const io::Image row = compose_contact_sheet(cells, o);
    EXPECT_EQ(row.width, 5 * 68 + 4);
    EXPECT_EQ(row.height, 48 + 8);
    EXPECT_THROW(compose_contact_sheet({}, o), Error);
}

TEST(ContactSheet, ViewSheetOfOneModel) {
    io::Scene s;
    s.parts.push_back(test::make_box_part("a", {0, 0, 0}, {1, 2, 1}));
    Renderer r;
    RenderOptions o;
    o.width = o.height = 96;
    const io::Image sheet =
        render_view_sheet(r, s, {View::iso, View::front, View::side, View::top}, o);
    EXPECT_EQ(sheet.width, 2 * (96 + 8) + 8);
    // Each quadrant holds a rendering.
    for (int i = 0; i < 4; ++i) {
        const int x = 8 + (i % 2) * 104, y = 8 + (i / 2) * (96 + 14 + 8);
        io::Image cell(96, 96);
        for (int yy = 0; yy < 96; ++yy)
            for (int xx = 0; xx < 96; ++xx)
                std::copy_n(sheet.at(x + xx, y + yy), 4, cell.at(xx, yy));
        EXPECT_GT(test::measure_non_white(cell).pixels, 500u) << "view " << i;
    }
}

TEST(ContactSheet, ModelSheetFromFiles) {
    test::TempDir dir;
    std::vector<std::string> paths;
    for (int i = 0; i < 3; ++i) {
        io::Scene s;
        s.parts.push_back(test::make_box_part("a", {0, 0, 0}, {1.0f + i, 1, 1}));
        s.parts.push_back(test::make_box_part("b", {0, 1, 0}, {1, 2, 1}));
        const std::string p = (dir / ("model_" + std::to_string(i) + ".glb")).string();
        io::export_scene(s, p);
        paths.push_back(p);
    }
    Renderer r;
    RenderOptions o;
    o.width = o.height = 64;
    const io::Image sheet = render_model_sheet(r, paths, {}, {View::iso, View::front}, o);
    // Several models and several views: one row per model, one column per view.
    EXPECT_EQ(sheet.width, 2 * (64 + 8) + 8);
    EXPECT_EQ(sheet.height, 3 * (64 + 14 + 8) + 8);

    // A file that fails becomes a grey cell and a failure record; the others still render.
    paths.push_back((dir / "missing.glb").string());
    std::vector<SheetFailure> failures;
    const io::Image partial = render_model_sheet(r, paths, {}, {View::iso}, o, {}, &failures);
    ASSERT_EQ(failures.size(), 1u);
    EXPECT_EQ(failures[0].path, paths.back());
    EXPECT_EQ(failures[0].kind, ErrorKind::input);
    EXPECT_NE(failures[0].message.find("missing.glb"), std::string::npos) << failures[0].message;
    // 4 cells, 2 columns: the failed one is the bottom-right cell.
    ASSERT_EQ(partial.width, 2 * (64 + 8) + 8);
    ASSERT_EQ(partial.height, 2 * (64 + 14 + 8) + 8);
    const std::uint8_t* grey = partial.at(8 + 72 + 32, 8 + 86 + 32);
    EXPECT_EQ(int(grey[0]), 200);
    EXPECT_EQ(int(grey[1]), 200);
    EXPECT_EQ(int(grey[2]), 200);

    ContactSheetOptions strict;
    strict.keep_going = false;
    try {
        render_model_sheet(r, paths, {}, {View::iso}, o, strict);
        FAIL() << "no error for a missing file";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("missing.glb"), std::string::npos) << e.what();
    }
    // When every file fails there is no sheet: the first error is thrown.
    try {
        render_model_sheet(r, {paths.back(), (dir / "also_missing.glb").string()}, {}, {View::iso},
                           o);
        FAIL() << "no error when every file fails";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("missing.glb"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace partasm::pipeline
