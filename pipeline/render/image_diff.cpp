// Comparing two images: mean squared difference, PSNR and differing pixels.
#include "pipeline/render/image_diff.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace partasm::pipeline {

ImageDiff diff_images(const io::Image& a, const io::Image& b, const ImageDiffOptions& options) {
    ImageDiff d;
    d.same_size = a.width == b.width && a.height == b.height;
    if (!d.same_size) return d;
    d.pixel_count = a.pixel_count();
    d.diff_image = io::Image(a.width, a.height, {255, 255, 255, 255});
    // Integer sums so that the result does not depend on summation order.
    unsigned long long sum_sq = 0;
    for (std::size_t i = 0; i < d.pixel_count; ++i) {
        const std::uint8_t* pa = &a.pixels[i * 4];
        const std::uint8_t* pb = &b.pixels[i * 4];
        int worst = 0;
        for (int c = 0; c < 4; ++c) {
            const int diff = std::abs(int(pa[c]) - int(pb[c]));
            sum_sq += static_cast<unsigned long long>(diff * diff);
            worst = std::max(worst, diff);
        }
        d.max_abs_diff = std::max(d.max_abs_diff, worst);
        std::uint8_t* out = &d.diff_image.pixels[i * 4];
        if (worst > options.threshold) {
            ++d.differing_pixels;
            // Red from light (a difference of 1) to full (64 and more).
            const double t = std::min(1.0, 0.35 + 0.65 * worst / 64.0);
            const auto other = static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - t)));
            out[0] = 255;
            out[1] = out[2] = other;
        } else {
            // Luminance of a, composited on white by its alpha, faded towards white.
            const double lum = (0.2126 * pa[0] + 0.7152 * pa[1] + 0.0722 * pa[2]) / 255.0;
            const double alpha = pa[3] / 255.0;
            const double shown = alpha * lum + (1.0 - alpha);
            out[0] = out[1] = out[2] =
                static_cast<std::uint8_t>(std::lround(255.0 * (0.75 + 0.25 * shown)));
        }
    }
    const double values = static_cast<double>(d.pixel_count) * 4.0;
    d.mse = values > 0 ? static_cast<double>(sum_sq) / values : 0.0;
    d.psnr = d.mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / d.mse)
                       : std::numeric_limits<double>::infinity();
    return d;
}

}  // namespace partasm::pipeline
