// Captions on images: a small built-in bitmap font (stb_easy_font, ASCII only), drawn as solid
// pixel rectangles. No font file is needed at run time and the pixels are the same on every
// machine, which keeps contact sheets comparable byte for byte.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "io/image.h"

namespace partasm::pipeline {

struct TextStyle {
    /// Integer magnification of the 1x font (about 7 px capital height, 12 px line height).
    int scale = 1;
    std::array<std::uint8_t, 4> color{0, 0, 0, 255};  ///< RGBA, sRGB
};

/// Width in pixels of one line of text at `scale`. Characters outside printable ASCII count
/// as '?'.
int text_width(std::string_view text, int scale);

/// Height in pixels of one line of text at `scale` (12 * scale).
int text_line_height(int scale);

/// The text, shortened with a trailing "..." where needed so that it is at most `max_width`
/// pixels wide at `scale`; empty when not even "..." fits.
std::string fit_text(std::string_view text, int max_width, int scale);

/// Draws one line of text with its top-left corner at (x, y) (pixels, y down), clipped to the
/// image. Replaces pixels (no blending).
void draw_text(io::Image& image, int x, int y, std::string_view text, const TextStyle& style);

}  // namespace partasm::pipeline
