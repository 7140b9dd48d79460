// Comparing two images: PSNR, largest channel difference, count of differing pixels and a
// picture of where they differ. Golden image tests and `partasm diff` use it.
#pragma once

#include <cstddef>

#include "io/image.h"

namespace partasm::pipeline {

struct ImageDiffOptions {
    /// A pixel counts as differing when any of its RGBA channels differs by more than this
    /// (0..255; default 0: any difference).
    int threshold = 0;
};

struct ImageDiff {
    bool same_size = false;  ///< when false, nothing else is computed (psnr 0)
    double mse = 0.0;        ///< mean squared difference over all RGBA channel values (0..255)
    /// Peak signal-to-noise ratio in dB, 10 log10(255^2 / mse), over RGBA; +infinity for
    /// identical images.
    double psnr = 0.0;
    int max_abs_diff = 0;  ///< largest channel difference, 0..255
    std::size_t differing_pixels = 0;
    std::size_t pixel_count = 0;
    /// Same size as the inputs: the first image as faint grey, differing pixels in red, darker
    /// for larger differences. Empty when the sizes differ.
    io::Image diff_image;
};

/// Compares a and b channel by channel. Never throws for valid images.
ImageDiff diff_images(const io::Image& a, const io::Image& b, const ImageDiffOptions& options = {});

}  // namespace partasm::pipeline
