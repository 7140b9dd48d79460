// Tests of pipeline/render/image_text.h: the built-in caption font.
#include "pipeline/render/image_text.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace partasm::pipeline {
namespace {

using io::Image;

TEST(ImageText, DrawsWithinItsMeasuredBox) {
    Image img(100, 30, {255, 255, 255, 255});
    const int w = text_width("Chair 42", 2);
    EXPECT_GT(w, 40);
    draw_text(img, 5, 3, "Chair 42", TextStyle{2, {0, 0, 0, 255}});
    int x0 = 1000, x1 = -1, y0 = 1000, y1 = -1;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            if (img.at(x, y)[0] == 0) {
                x0 = std::min(x0, x);
                x1 = std::max(x1, x);
                y0 = std::min(y0, y);
                y1 = std::max(y1, y);
            }
    ASSERT_GE(x1, 0) << "nothing drawn";
    EXPECT_GE(x0, 5);
    EXPECT_LE(x1, 5 + w);
    EXPECT_GE(y0, 3);
    EXPECT_LE(y1, 3 + text_line_height(2));
    EXPECT_EQ(fit_text("a very long caption indeed", 60, 1).substr(0, 1), "a");
    EXPECT_LE(text_width(fit_text("a very long caption indeed", 60, 1), 1), 60);
}

}  // namespace
}  // namespace partasm::pipeline
