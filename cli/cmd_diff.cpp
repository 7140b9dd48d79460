// partasm diff: compares two outputs, dispatching on the extension: images (PSNR, largest channel
// difference, differing pixels, diff image; pipeline/render/image_diff.h), assembly reports (.json,
// pipeline/report/scene_diff.h) and models (any importable format: part names, transforms, geometry
// hashes; pipeline/report/scene_diff.h). Exit 0 within tolerance, 1 outside.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/option_alias.h"
#include "io/error.h"
#include "io/assembly_report.h"
#include "io/image.h"
#include "io/import.h"
#include "pipeline/render/image_diff.h"
#include "pipeline/report/scene_diff.h"

namespace partasm::cli {

namespace {

struct DiffArgs {
    std::string a, b;
    double min_psnr = 40.0;
    int threshold = 0;
    double tolerance = pipeline::SceneDiffOptions{}.tolerance;
    std::string out;
    bool json = false;
};

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    return ext;
}

bool is_image_extension(const std::string& ext) {
    return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tga";
}

/// Exit 0 when the images have the same size and PSNR >= min_psnr, 1 otherwise.
int run_image_diff(const DiffArgs& c) {
    const io::Image a = io::read_png(c.a);
    const io::Image b = io::read_png(c.b);
    pipeline::ImageDiffOptions options;
    options.threshold = c.threshold;
    const pipeline::ImageDiff d = pipeline::diff_images(a, b, options);
    const bool ok = d.same_size && d.psnr >= c.min_psnr;
    if (!d.diff_image.empty() && !c.out.empty()) io::write_png(d.diff_image, c.out);
    if (c.json) {
        nlohmann::json j;
        j["a"] = c.a;
        j["b"] = c.b;
        j["same_size"] = d.same_size;
        j["size_a"] = {a.width, a.height};
        j["size_b"] = {b.width, b.height};
        if (d.same_size) {
            j["psnr_db"] = std::isinf(d.psnr) ? nlohmann::json(nullptr) : nlohmann::json(d.psnr);
            j["identical"] = d.max_abs_diff == 0;
            j["mse"] = d.mse;
            j["max_abs_diff"] = d.max_abs_diff;
            j["differing_pixels"] = d.differing_pixels;
            j["pixel_count"] = d.pixel_count;
        }
        j["min_psnr_db"] = c.min_psnr;
        j["within_tolerance"] = ok;
        std::printf("%s\n", j.dump(2).c_str());
    } else if (!d.same_size) {
        std::printf("sizes differ: %dx%d vs %dx%d\nresult: outside tolerance\n", a.width, a.height,
                    b.width, b.height);
    } else {
        if (std::isinf(d.psnr))
            std::printf("psnr: inf dB (identical)\n");
        else
            std::printf("psnr: %.2f dB\n", d.psnr);
        std::printf("max_abs_diff: %d\n", d.max_abs_diff);
        std::printf("differing_pixels: %zu of %zu (%.3f%%)\n", d.differing_pixels, d.pixel_count,
                    100.0 * static_cast<double>(d.differing_pixels) /
                        static_cast<double>(std::max<std::size_t>(1, d.pixel_count)));
        std::printf("result: %s tolerance (psnr >= %.2f dB)\n", ok ? "within" : "outside",
                    c.min_psnr);
    }
    if (!c.out.empty() && d.diff_image.empty())
        spdlog::warn("diff: no diff image written: the sizes differ");
    return ok ? 0 : 1;
}

/// Models or assembly reports: exit 0 when within tolerance, 1 otherwise.
int run_scene_diff(const DiffArgs& c, bool reports) {
    pipeline::SceneDiffOptions options;
    options.tolerance = c.tolerance;
    const pipeline::SceneDiff d =
        reports ? pipeline::diff_assembly_reports(io::read_assembly_report(c.a),
                                                  io::read_assembly_report(c.b), options)
                : pipeline::diff_scenes(io::import_scene(c.a), io::import_scene(c.b), options);
    const std::string text =
        c.json ? pipeline::scene_diff_json(d, options) : pipeline::scene_diff_text(d, options);
    std::fputs(text.c_str(), stdout);
    return d.within_tolerance ? 0 : 1;
}

int run_diff(const DiffArgs& c) {
    const std::string ea = lower_extension(c.a), eb = lower_extension(c.b);
    if (is_image_extension(ea) && is_image_extension(eb)) return run_image_diff(c);
    if (ea == ".json" && eb == ".json") return run_scene_diff(c, true);
    if (io::is_importable_extension(ea) && io::is_importable_extension(eb))
        return run_scene_diff(c, false);
    throw Error(ErrorKind::usage, "diff: cannot compare '" + c.a + "' and '" + c.b +
                                      "': give two images (.png, .jpg, .bmp, .tga), two assembly "
                                      "reports (.json) or two models (.glb, .gltf, .obj, ...)");
}

}  // namespace

PARTASM_COMMAND(
    "diff",
    "Compare two images (PSNR, diff image), two assembled models (part names, transforms, "
    "geometry hashes) or two assembly reports; exit 0 within tolerance, 1 outside",
    61, [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
        auto c = std::make_shared<DiffArgs>();
        app.add_option("a", c->a, "First file (reference)")->required();
        app.add_option("b", c->b, "Second file")->required();
        app.add_option("--psnr", c->min_psnr,
                       "Images: least PSNR in dB (over RGBA) that counts as equal; exit 1 below it")
            ->capture_default_str();
        app.add_option("--threshold", c->threshold,
                       "Images: a pixel differs when a channel differs by more than this (0..255)")
            ->capture_default_str()
            ->check(CLI::Range(0, 255));
        app.add_option("--tol", c->tolerance,
                       "Models and reports: largest transform-entry difference and vertex distance "
                       "(file units) that count as equal")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("-o,--output", c->out,
                       "Images: write a diff image (PNG), differing pixels in red");
        add_deprecated_alias(app, "--out", "--output", c->out);
        app.add_flag("--json", c->json, "Print the result as JSON");
        return [c] { return run_diff(*c); };
    });

}  // namespace partasm::cli
