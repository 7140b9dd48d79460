#include "pipeline/render/image_diff.h"

#include <gtest/gtest.h>

#include <cmath>

namespace partasm::pipeline {
namespace {

TEST(ImageDiff, IdenticalImagesHaveInfinitePsnr) {
    const io::Image a(10, 10, {10, 20, 30, 255});
    const ImageDiff d = diff_images(a, a);
    EXPECT_TRUE(d.same_size);
    EXPECT_TRUE(std::isinf(d.psnr));
    EXPECT_EQ(d.max_abs_diff, 0);
    EXPECT_EQ(d.differing_pixels, 0u);
    EXPECT_EQ(d.diff_image.width, 10);
}

TEST(ImageDiff, KnownDifferenceGivesKnownPsnr) {
    // One channel of one pixel off by 10 in a 10 x 10 RGBA image: MSE = 100 / 400 = 0.25,
    // PSNR = 10 log10(255^2 / 0.25) = 54.151 dB.
    const io::Image a(10, 10, {0, 0, 0, 255});
    io::Image b = a;
    b.at(3, 4)[1] = 10;
    const ImageDiff d = diff_images(a, b);
    EXPECT_NEAR(d.mse, 0.25, 1e-12);
    EXPECT_NEAR(d.psnr, 10.0 * std::log10(255.0 * 255.0 / 0.25), 1e-9);
    EXPECT_NEAR(d.psnr, 54.151, 1e-3);
    EXPECT_EQ(d.max_abs_diff, 10);
    EXPECT_EQ(d.differing_pixels, 1u);
    EXPECT_EQ(d.diff_image.at(3, 4)[0], 255);
    EXPECT_LT(d.diff_image.at(3, 4)[1], 200) << "differing pixel is red";
    EXPECT_EQ(d.diff_image.at(0, 0)[0], d.diff_image.at(0, 0)[1]) << "others are grey";
}

TEST(ImageDiff, ThresholdIgnoresSmallDifferences) {
    const io::Image a(4, 4, {100, 100, 100, 255});
    io::Image b = a;
    b.at(0, 0)[0] = 102;
    b.at(1, 0)[0] = 110;
    ImageDiffOptions o;
    o.threshold = 2;
    const ImageDiff d = diff_images(a, b, o);
    EXPECT_EQ(d.differing_pixels, 1u);
    EXPECT_EQ(d.max_abs_diff, 10);
}

TEST(ImageDiff, DifferentSizesAreReported) {
    const ImageDiff d = diff_images(io::Image(4, 4), io::Image(4, 5));
    EXPECT_FALSE(d.same_size);
    EXPECT_TRUE(d.diff_image.empty());
}

}  // namespace
}  // namespace partasm::pipeline
