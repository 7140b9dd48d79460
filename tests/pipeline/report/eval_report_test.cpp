// The eval report: JSON, Markdown, HTML, thumbnails, and the HTML rendered by headless Chromium.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>

#include "io/image.h"
#include "pipeline/assembly/kit.h"
#include "pipeline/report/eval_report.h"
#include "pipeline/assembly/pose_provider.h"
#include "pipeline/geometry/scramble.h"
#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

// A chair record with its true poses, from the scrambled fixture.
io::ShapeRecord chair_record() {
    const auto s = pipeline::scramble_scene(test::make_chair_scene(), 4);
    pipeline::KitOptions o;
    o.points = 300;
    pipeline::PreparedKit k = pipeline::prepare_kit(s.kit, o);
    std::map<std::string, Eigen::Matrix4d> m;
    for (std::size_t i = 0; i < s.kit.parts.size(); ++i)
        m[s.kit.parts[i].name] = s.kit_to_assembled[i];
    pipeline::KnownPoseProvider truth("truth", m);
    k.record.poses = truth.predict(k, {}).front();
    k.record.shape_id = "chair_0001";
    k.record.category = "chair";
    return k.record;
}

pipeline::EvalReport sample_report(const fs::path& dir) {
    const io::ShapeRecord r = chair_record();
    io::PoseMatrix moved = r.poses;
    moved(5, 1) += 0.5f;
    pipeline::Renderer renderer;
    pipeline::RenderOptions ro;
    ro.width = 256;
    ro.height = 128;
    fs::create_directories(dir / "thumbs");
    io::write_png(pipeline::render_truth_beside_prediction(renderer, r, r.poses, ro),
                  (dir / "thumbs/best.png").string());
    io::write_png(pipeline::render_truth_beside_prediction(renderer, r, moved, ro),
                  (dir / "thumbs/worst.png").string());

    pipeline::EvalReport rep;
    rep.model = "runs/chair";
    rep.data = "data/synth";
    rep.split = "test";
    rep.samples = 10;
    pipeline::MetricTable t;
    t.title = "Min-of-10, best per metric";
    t.note = "Reference selection: min SCD, max PA, max CA separately.";
    t.rows = {{"chair", 2, 12, 20, 0.0054, 0.0016, 0.628, 0.61, 0.4845},
              {"all", 2, 12, 20, 0.0054, 0.0016, 0.628, 0.61, 0.4845}};
    rep.tables = {t};
    rep.galleries = {
        {"Best", {{"chair_0001", "chair", 0.0, 1.0, 1.0, "thumbs/best.png"}}},
        {"Worst", {{"chair_0001", "chair", 0.02, 5.0 / 6.0, 0.5, "thumbs/worst.png"}}}};
    rep.shapes = {{"chair_0001",
                   "chair",
                   3,
                   0,
                   0.02,
                   2.0 / 3.0,
                   0.5,
                   4,
                   {0.001, 0.25, 0.0},
                   {0.001, 0.003, 0.0},
                   {0.001, 0.25, 0.0}},
                  {"chair_0002",
                   "chair",
                   1,
                   0,
                   0.01,
                   1.0,
                   0.0,
                   0,
                   {0.002},
                   {},
                   {},
                   io::TemplateSource{"chair_0107", "chair", 0.75}}};
    return rep;
}

TEST(EvalReport, WritesJsonMarkdownAndHtml) {
    test::TempDir dir;
    const auto rep = sample_report(dir.path());
    pipeline::write_eval_report(rep, dir.path().string());
    const auto j = nlohmann::json::parse(test::read_text(dir / "report.json"));
    EXPECT_EQ(j["schema"], "partasm.eval/1");
    EXPECT_EQ(j["tables"][0]["rows"][0]["pa"], 0.628);
    EXPECT_EQ(j["galleries"][1]["shapes"][0]["image"], "thumbs/worst.png");
    EXPECT_EQ(j["shapes"][0]["shape_id"], "chair_0001");
    EXPECT_EQ(j["shapes"][0]["part_cd"], nlohmann::json::parse("[0.001, 0.25, 0.0]"));
    // The swap diagnostics per part: the second part's rotation is right, its position not.
    EXPECT_EQ(j["shapes"][0]["part_cd_rotations"], nlohmann::json::parse("[0.001, 0.003, 0.0]"));
    EXPECT_EQ(j["shapes"][0]["part_cd_translations"], nlohmann::json::parse("[0.001, 0.25, 0.0]"));
    EXPECT_FALSE(j["shapes"][1].contains("part_cd_rotations"));  // not measured: no key
    // A template library's rows name the template copied; a network's have no such key.
    EXPECT_FALSE(j["shapes"][0].contains("template"));
    EXPECT_EQ(j["shapes"][1]["template"],
              nlohmann::json::parse(
                  R"({"id": "chair_0107", "category": "chair", "cost": 0.75, "unlike": false})"));
    const std::string md = test::read_text(dir / "report.md");
    EXPECT_NE(md.find("| chair | 2 | 0.0054 | 0.0016 | 62.80 | 61.00 | 48.45 |"), std::string::npos)
        << md;
    EXPECT_NE(md.find("![chair_0001](thumbs/best.png)"), std::string::npos) << md;
    const std::string html = test::read_text(dir / "report.html");
    EXPECT_NE(html.find("<table class=\"metrics\">"), std::string::npos);
    EXPECT_NE(html.find("src=\"thumbs/worst.png\""), std::string::npos);
}

TEST(EvalReport, EscapesNamesInHtml) {
    pipeline::EvalReport rep;
    rep.model = "<script>alert(1)</script>";
    const std::string html = pipeline::eval_report_html(rep);
    EXPECT_EQ(html.find("<script>alert"), std::string::npos);
    EXPECT_NE(html.find("&lt;script&gt;"), std::string::npos);
}

TEST(EvalReport, HtmlRendersTheNotesCodeSpans) {
    pipeline::EvalReport rep;
    pipeline::MetricTable t;
    t.title = "Rules";
    t.note = "The sample `partasm assemble --samples 4` keeps; `a<b`.";
    rep.tables = {t};
    const std::string html = pipeline::eval_report_html(rep);
    EXPECT_NE(html.find("<code>partasm assemble --samples 4</code>"), std::string::npos) << html;
    EXPECT_NE(html.find("<code>a&lt;b</code>"), std::string::npos) << html;
    EXPECT_EQ(html.find('`'), std::string::npos) << html;
}

TEST(EvalReport, TruthBesidePredictionShowsBothHalves) {
    const io::ShapeRecord r = chair_record();
    pipeline::Renderer renderer;
    pipeline::RenderOptions ro;
    ro.width = 200;
    ro.height = 100;
    const io::Image img = pipeline::render_truth_beside_prediction(renderer, r, r.poses, ro);
    // Both halves carry non-white pixels.
    auto inked = [&](int x0, int x1) {
        int n = 0;
        for (int y = 0; y < img.height; ++y)
            for (int x = x0; x < x1; ++x) {
                const std::uint8_t* p = &img.pixels[std::size_t(4 * (y * img.width + x))];
                n += (p[0] < 200 || p[1] < 200 || p[2] < 200);
            }
        return n;
    };
    EXPECT_GT(inked(0, img.width / 2), 100);
    EXPECT_GT(inked(img.width / 2, img.width), 100);
}

// Opens report.html in a real headless browser (Debian's chromium) and reads back what rendered.
TEST(EvalReport, RendersInHeadlessChromium) {
    const auto which = test::run_shell("command -v chromium");
    if (which.exit_code != 0) GTEST_SKIP() << "chromium not installed";
    test::TempDir dir;
    pipeline::write_eval_report(sample_report(dir.path()), dir.path().string());
    const auto r = test::run_shell(
        "chromium --headless --no-sandbox --disable-gpu --virtual-time-budget=5000 "
        "--user-data-dir=" +
            test::shell_quote((dir / "profile").string()) + " --dump-dom " +
            test::shell_quote("file://" + (dir / "report.html").string()) + " 2>/dev/null",
        120);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex("data-images-total=\"(\\d+)\"")))
        << r.out.substr(0, 500);
    EXPECT_EQ(m[1], "2");
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex("data-images-loaded=\"(\\d+)\"")));
    EXPECT_EQ(m[1], "2") << "an image of the report did not load";
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex("data-tables-rendered=\"(\\d+)\"")));
    EXPECT_EQ(m[1], "1");
}

}  // namespace
}  // namespace partasm
