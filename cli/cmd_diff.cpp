// partasm diff: compares two outputs. Images (PNG) for now: PSNR, largest channel difference,
// differing pixels, and a diff image. Other kinds (GLB, JSON reports) dispatch from here on
// their extension as they are added.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "io/error.h"
#include "io/image.h"
#include "pipeline/image_diff.h"

namespace partasm::cli {

namespace {

struct DiffCommand {
    std::string a, b;
    double min_psnr = 40.0;
    int threshold = 0;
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
int run_image_diff(const DiffCommand& c) {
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
        std::printf("sizes differ: %dx%d vs %dx%d\nresult: outside tolerance\n", a.width,
                    a.height, b.width, b.height);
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

int run_diff(const DiffCommand& c) {
    const std::string ea = lower_extension(c.a), eb = lower_extension(c.b);
    if (is_image_extension(ea) && is_image_extension(eb)) return run_image_diff(c);
    throw Error(ErrorKind::usage, "diff: cannot compare '" + c.a + "' and '" + c.b +
                                      "': only images (.png, .jpg, .bmp, .tga) are compared so far");
}

}  // namespace

PARTASM_COMMAND(
    "diff", "Compare two images: PSNR, largest difference, differing pixels, diff image", 61,
    [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
        auto c = std::make_shared<DiffCommand>();
        app.add_option("a", c->a, "First file (reference)")->required();
        app.add_option("b", c->b, "Second file")->required();
        app.add_option("--psnr", c->min_psnr,
                       "Least PSNR in dB (over RGBA) that counts as equal; exit 1 below it")
            ->capture_default_str();
        app.add_option("--threshold", c->threshold,
                       "A pixel differs when a channel differs by more than this (0..255)")
            ->capture_default_str()
            ->check(CLI::Range(0, 255));
        app.add_option("--out", c->out, "Write a diff image (PNG): differing pixels in red");
        app.add_flag("--json", c->json, "Print the result as JSON");
        return [c] { return run_diff(*c); };
    });

}  // namespace partasm::cli
