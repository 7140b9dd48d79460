#include "pipeline/render/renderer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>

#include "io/error.h"
#include "io/image.h"
#include "tests/pipeline/render_fixtures.h"
#include "tests/support/test_support.h"

namespace partasm::pipeline {
namespace {

using test::make_box_part;
using test::measure_coverage;

io::Scene box_scene(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
    io::Scene s;
    s.parts.push_back(make_box_part("box", lo, hi));
    return s;
}

RenderOptions ortho_front(int size, double margin) {
    RenderOptions o;
    o.width = o.height = size;
    o.view = View::front;
    o.projection = Projection::orthographic;
    o.margin = margin;
    o.background = Background::transparent;
    return o;
}

// PARTASM_RENDER_TEST_OUT=<folder> keeps the test renderings there, to look at.
const io::Image& keep(const io::Image& img, const std::string& name) {
    if (const char* dir = std::getenv("PARTASM_RENDER_TEST_OUT"))
        io::write_png(img, std::string(dir) + "/" + name + ".png");
    return img;
}

// One renderer for the whole suite: the context costs more than the small renders.
Renderer& renderer() {
    static Renderer r;
    return r;
}

TEST(RenderSilhouette, OrthographicFrontBoxMatchesAnalyticProjection) {
    // A 2 x 1 x 0.5 box seen from the front (+Z, Y up): its width limits the fit, so with a
    // margin of 0.1 it spans 80% of the 200 px width: x in [20, 180), and 80 px of height
    // centred: y in [60, 140). All edges fall on pixel boundaries.
    const io::Scene s = box_scene({-1.0f, -0.5f, -0.25f}, {1.0f, 0.5f, 0.25f});
    const io::Image img = keep(renderer().render(s, ortho_front(200, 0.1)), "ortho_front_box");
    ASSERT_EQ(img.width, 200);
    ASSERT_EQ(img.height, 200);
    const auto c = measure_coverage(img);
    EXPECT_EQ(c.x0, 20);
    EXPECT_EQ(c.x1, 180);
    EXPECT_EQ(c.y0, 60);
    EXPECT_EQ(c.y1, 140);
    EXPECT_NEAR(static_cast<double>(c.pixels), 160.0 * 80.0, 160.0)
        << "covered pixels vs the analytic 160 x 80";
    EXPECT_NEAR(c.alpha_sum, 160.0 * 80.0, 40.0) << "anti-aliased area vs analytic";
}

TEST(RenderSilhouette, OrthographicOffGridAreaMatchesAnalyticArea) {
    // Box 1.3 x 0.7 offset from the origin: the fit centres it; edges fall inside pixels, so
    // the MSAA coverage (sum of alpha) must match the analytic area to a fraction of the
    // perimeter.
    const io::Scene s = box_scene({0.2f, 1.0f, 0.0f}, {1.5f, 1.7f, 0.3f});
    const RenderOptions o = ortho_front(173, 0.07);
    const io::Image img = keep(renderer().render(s, o), "ortho_off_grid_box");
    const double width_px = 173 * (1 - 2 * 0.07);
    const double height_px = width_px * 0.7 / 1.3;
    const auto c = measure_coverage(img);
    EXPECT_NEAR(c.alpha_sum, width_px * height_px, 0.25 * 2 * (width_px + height_px))
        << "expected " << width_px << " x " << height_px;
    EXPECT_NEAR(c.x1 - c.x0, width_px, 1.01);
    EXPECT_NEAR(c.y1 - c.y0, height_px, 1.01);
    EXPECT_NEAR(0.5 * (c.x0 + c.x1), 86.5, 1.0);
    EXPECT_NEAR(0.5 * (c.y0 + c.y1), 86.5, 1.0);
}

TEST(RenderSilhouette, PerspectiveBoundingBoxMatchesCameraProjection) {
    const io::Scene s = box_scene({-0.4f, 0.0f, -0.3f}, {0.4f, 1.2f, 0.3f});
    RenderOptions o;
    o.width = 240;
    o.height = 180;
    o.view = View::iso;
    o.background = Background::transparent;
    o.margin = 0.08;
    const io::Image img = keep(renderer().render(s, o), "perspective_iso_box");
    const Camera cam = fit_camera(io::world_bounds(s), s.up_axis, o);
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
    const io::Bounds b = io::world_bounds(s);
    for (int i = 0; i < 8; ++i) {
        const Eigen::Vector3d p((i & 1) ? b.max.x() : b.min.x(), (i & 2) ? b.max.y() : b.min.y(),
                                (i & 4) ? b.max.z() : b.min.z());
        const Eigen::Vector2d px = project_to_pixel(cam, p, o.width, o.height);
        x0 = std::min(x0, px.x());
        x1 = std::max(x1, px.x());
        y0 = std::min(y0, px.y());
        y1 = std::max(y1, px.y());
    }
    const auto c = measure_coverage(img);
    EXPECT_NEAR(c.x0, x0, 1.0);
    EXPECT_NEAR(c.x1, x1, 1.0);
    EXPECT_NEAR(c.y0, y0, 1.0);
    EXPECT_NEAR(c.y1, y1, 1.0);
    // The fit leaves the margin free and touches it on at least one side.
    EXPECT_GE(x0, 0.08 * 240 - 0.5);
    EXPECT_LE(x1, 0.92 * 240 + 0.5);
    EXPECT_GE(y0, 0.08 * 180 - 0.5);
    EXPECT_LE(y1, 0.92 * 180 + 0.5);
    const double slack =
        std::min({x0 - 0.08 * 240, 0.92 * 240 - x1, y0 - 0.08 * 180, 0.92 * 180 - y1});
    EXPECT_LT(slack, 1.0) << "the box should touch the margin";
}

TEST(RenderViews, ViewsLookAlongTheDocumentedAxes) {
    // 1 (x) x 3 (y) x 0.5 (z), Y up: front sees x-y (1 : 3), side sees z-y (0.5 : 3), top sees
    // x-z (1 : 0.5).
    const io::Scene s = box_scene({0, 0, 0}, {1.0f, 3.0f, 0.5f});
    const auto aspect = [&](View v) {
        RenderOptions o = ortho_front(240, 0.1);
        o.view = v;
        const auto c =
            measure_coverage(keep(renderer().render(s, o), std::string("view_") + to_string(v)));
        return double(c.x1 - c.x0) / double(c.y1 - c.y0);
    };
    EXPECT_NEAR(aspect(View::front), 1.0 / 3.0, 0.02);
    EXPECT_NEAR(aspect(View::side), 0.5 / 3.0, 0.02);
    EXPECT_NEAR(aspect(View::top), 2.0, 0.05);
}

TEST(RenderViews, ZUpScenesStandUpright) {
    io::Scene s = box_scene({0, 0, 0}, {1.0f, 0.5f, 3.0f});
    s.up_axis = io::UpAxis::z;
    RenderOptions o = ortho_front(240, 0.1);
    const auto c = measure_coverage(renderer().render(s, o));
    EXPECT_NEAR(double(c.x1 - c.x0) / double(c.y1 - c.y0), 1.0 / 3.0, 0.02)
        << "front of a Z-up scene: X across, Z up";
}

// Angle between two colours as RGB directions, degrees: lighting scales a colour, so its
// direction identifies the palette entry.
double colour_angle(const std::uint8_t* p, std::array<std::uint8_t, 3> q) {
    const Eigen::Vector3d a(p[0], p[1], p[2]), b(q[0], q[1], q[2]);
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

io::Scene two_boxes() {
    io::Scene s;
    s.parts.push_back(make_box_part("left", {-2.0f, 0.0f, 0.0f}, {-0.5f, 1.0f, 1.0f}));
    s.parts.push_back(make_box_part("right", {0.5f, 0.0f, 0.0f}, {2.0f, 1.0f, 1.0f}));
    return s;
}

TEST(RenderColors, PartColoursAppearWhereThePartsAre) {
    const io::Scene s = two_boxes();
    RenderOptions o = ortho_front(200, 0.1);
    const Camera cam = fit_camera(io::world_bounds(s), s.up_axis, o);
    const io::Image img = keep(renderer().render(s, o), "part_colours");
    const Eigen::Vector2d left = project_to_pixel(cam, {-1.25, 0.5, 1.0}, 200, 200);
    const Eigen::Vector2d right = project_to_pixel(cam, {1.25, 0.5, 1.0}, 200, 200);
    const std::uint8_t* pl = img.at(int(left.x()), int(left.y()));
    const std::uint8_t* pr = img.at(int(right.x()), int(right.y()));
    EXPECT_LT(colour_angle(pl, palette_color(0)), 6.0);
    EXPECT_LT(colour_angle(pr, palette_color(1)), 6.0);
    EXPECT_GT(colour_angle(pl, palette_color(1)), 20.0);
    // The gap between the boxes stays background.
    const Eigen::Vector2d gap = project_to_pixel(cam, {0.0, 0.5, 1.0}, 200, 200);
    EXPECT_EQ(img.at(int(gap.x()), int(gap.y()))[3], 0);
}

TEST(RenderColors, EqualClassIdsShareAColour) {
    const io::Scene s = two_boxes();
    RenderOptions o = ortho_front(200, 0.1);
    o.color = ColorMode::class_id;
    o.class_ids = {5, 5};
    const Camera cam = fit_camera(io::world_bounds(s), s.up_axis, o);
    const io::Image img = renderer().render(s, o);
    const Eigen::Vector2d left = project_to_pixel(cam, {-1.25, 0.5, 1.0}, 200, 200);
    const Eigen::Vector2d right = project_to_pixel(cam, {1.25, 0.5, 1.0}, 200, 200);
    const std::uint8_t* pl = img.at(int(left.x()), int(left.y()));
    const std::uint8_t* pr = img.at(int(right.x()), int(right.y()));
    for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(pl[ch], pr[ch]) << "channel " << ch;
    EXPECT_LT(colour_angle(pl, palette_color(5)), 6.0);

    o.class_ids = {1, 2, 3};
    EXPECT_THROW(renderer().render(s, o), Error);
}

TEST(RenderColors, ClassesDefaultToLabels) {
    io::Scene s = two_boxes();
    s.parts[0].label = s.parts[1].label = "leg";
    RenderOptions o;
    o.color = ColorMode::class_id;
    const auto colors = part_colors(s, o);
    EXPECT_EQ(colors[0], colors[1]);
}

TEST(RenderColors, MaterialBaseColourAndTexture) {
    io::Scene s = two_boxes();
    io::Material red;
    red.base_color = {0.8f, 0.02f, 0.02f, 1.0f};
    s.materials.push_back(red);
    s.parts[0].set_material(0);
    // Right box: a texture whose left half is green, right half blue, on a white base.
    test::TempDir dir;
    io::Image tex(4, 4, {0, 200, 0, 255});
    for (int y = 0; y < 4; ++y)
        for (int x = 2; x < 4; ++x) {
            tex.at(x, y)[1] = 0;
            tex.at(x, y)[2] = 220;
        }
    io::write_png(tex, (dir / "tex.png").string());
    io::Material textured;
    textured.base_color_texture = "tex.png";
    s.materials.push_back(textured);
    s.parts[1].set_material(1);
    s.base_dir = dir.path().string();
    RenderOptions o = ortho_front(200, 0.1);
    o.color = ColorMode::material;
    const Camera cam = fit_camera(io::world_bounds(s), s.up_axis, o);
    const io::Image img = keep(renderer().render(s, o), "material_texture");
    const auto at = [&](double x, double y) {
        const Eigen::Vector2d p = project_to_pixel(cam, {x, y, 1.0}, 200, 200);
        return img.at(int(p.x()), int(p.y()));
    };
    const std::uint8_t* pl = at(-1.25, 0.5);
    EXPECT_GT(pl[0], 3 * pl[1]) << "red material";
    // The box's +Z face has u along +X: u < 0.5 green, u > 0.5 blue.
    const std::uint8_t* g = at(0.8, 0.5);
    const std::uint8_t* b = at(1.7, 0.5);
    EXPECT_GT(g[1], 3 * std::max(g[0], g[2])) << "green texel";
    EXPECT_GT(b[2], 3 * std::max(b[0], b[1])) << "blue texel";
}

TEST(RenderDeterminism, SameInputGivesTheSameBytes) {
    io::Scene s = two_boxes();
    s.parts[1].transform.block<3, 3>(0, 0) =
        Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
    RenderOptions o;
    o.width = 160;
    o.height = 120;
    o.outline = true;
    const io::Image a = keep(renderer().render(s, o), "determinism_outline_iso");
    Renderer second;
    const io::Image b = second.render(s, o);
    EXPECT_TRUE(a.pixels == b.pixels);
    EXPECT_EQ(io::encode_png(a), io::encode_png(b));
}

TEST(RenderBackground, WhiteOrTransparent) {
    const io::Scene s = two_boxes();
    RenderOptions o = ortho_front(64, 0.1);
    o.background = Background::white;
    const io::Image w = renderer().render(s, o);
    EXPECT_EQ(w.at(0, 0)[0], 255);
    EXPECT_EQ(w.at(0, 0)[3], 255);
    o.background = Background::transparent;
    const io::Image t = renderer().render(s, o);
    EXPECT_EQ(t.at(0, 0)[3], 0);
    EXPECT_EQ(t.at(32, 32)[3], 0) << "the gap between the boxes";
}

TEST(RenderOutline, DarkensEdgesWithoutChangingCoverage) {
    const io::Scene s = two_boxes();
    RenderOptions o = ortho_front(200, 0.1);
    const io::Image plain = renderer().render(s, o);
    o.outline = true;
    const io::Image outlined = keep(renderer().render(s, o), "outline_front");
    EXPECT_EQ(measure_coverage(plain).pixels, measure_coverage(outlined).pixels);
    const auto c = measure_coverage(outlined);
    // The left box's left edge, half way up, is outline-dark.
    const std::uint8_t* edge = outlined.at(c.x0, (c.y0 + c.y1) / 2);
    EXPECT_LT(edge[0] + edge[1] + edge[2], 3 * 60);
    const std::uint8_t* inner = plain.at(c.x0, (c.y0 + c.y1) / 2);
    EXPECT_GT(inner[0] + inner[1] + inner[2], 3 * 60);
}

TEST(RenderSizes, AnySizeAndNoMsaa) {
    const io::Scene s = two_boxes();
    RenderOptions o;
    o.width = 37;
    o.height = 301;
    o.samples = 1;
    const io::Image img = renderer().render(s, o);
    EXPECT_EQ(img.width, 37);
    EXPECT_EQ(img.height, 301);
    EXPECT_GT(test::measure_non_white(img).pixels, 100u);
}

TEST(RenderErrors, EmptySceneIsAnError) {
    io::Scene s;
    try {
        renderer().render(s, RenderOptions{});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::geometry);
        EXPECT_NE(std::string(e.what()).find("no triangles"), std::string::npos) << e.what();
    }
}

TEST(RenderErrors, NonexistentEglDeviceIsAClearError) {
    try {
        Renderer r(EglOptions{999});
        FAIL() << "opened EGL device 999";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::usage);
        EXPECT_NE(std::string(e.what()).find("EGL device 999 does not exist"), std::string::npos)
            << e.what();
    }
}

TEST(RenderContext, ExplicitDeviceZeroRenders) {
    // Mesa lists its software rasteriser as EGL device 0; a GPU machine lists the GPU there.
    if (list_egl_devices().empty()) GTEST_SKIP() << "no EGL devices enumerated";
    Renderer r(EglOptions{0});
    const io::Image img = r.render(two_boxes(), ortho_front(64, 0.1));
    EXPECT_GT(measure_coverage(img).pixels, 100u);
    EXPECT_NE(r.description().find("EGL device 0"), std::string::npos) << r.description();
}

TEST(RenderOptionsParsing, NamesRoundTripAndUnknownNamesAreUsageErrors) {
    for (View v : {View::iso, View::front, View::side, View::top})
        EXPECT_EQ(parse_view(to_string(v)), v);
    EXPECT_EQ(parse_views("iso,front,top").size(), 3u);
    EXPECT_THROW(parse_views(""), Error);
    EXPECT_THROW(parse_view("back"), Error);
    EXPECT_EQ(parse_color_mode("class"), ColorMode::class_id);
    EXPECT_THROW(parse_color_mode("rainbow"), Error);
    EXPECT_EQ(parse_projection("ortho"), Projection::orthographic);
    EXPECT_EQ(parse_background("transparent"), Background::transparent);
}

TEST(RenderPalette, IsStableAndDistinct) {
    EXPECT_EQ(palette_color(0), palette_color(0));
    for (int i = 0; i < 40; ++i)
        for (int j = i + 1; j < 40; ++j)
            EXPECT_NE(palette_color(i), palette_color(j)) << i << " " << j;
}

}  // namespace
}  // namespace partasm::pipeline
