// Drawing captions with stb_easy_font's built-in bitmap font.
#include "pipeline/render/image_text.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#include <stb/stb_easy_font.h>
#pragma GCC diagnostic pop

namespace partasm::pipeline {

namespace {

// stb_easy_font takes mutable, NUL-terminated ASCII.
std::string printable(std::string_view text) {
    std::string s(text);
    for (char& c : s)
        if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
    return s;
}

}  // namespace

int text_width(std::string_view text, int scale) {
    if (text.empty()) return 0;
    std::string s = printable(text);
    return stb_easy_font_width(s.data()) * std::max(1, scale);
}

int text_line_height(int scale) { return 12 * std::max(1, scale); }

std::string fit_text(std::string_view text, int max_width, int scale) {
    if (text_width(text, scale) <= max_width) return std::string(text);
    for (std::size_t n = text.size(); n-- > 0;) {
        std::string candidate = std::string(text.substr(0, n)) + "...";
        if (text_width(candidate, scale) <= max_width) return candidate;
    }
    return {};
}

void draw_text(io::Image& image, int x, int y, std::string_view text, const TextStyle& style) {
    if (text.empty() || image.empty()) return;
    std::string s = printable(text);
    // stb_easy_font needs at most ~270 bytes per character; 64 bytes per quad, 4 vertices.
    std::vector<char> buffer(s.size() * 400 + 64);
    const int quads = stb_easy_font_print(0.0f, 0.0f, s.data(), nullptr, buffer.data(),
                                          static_cast<int>(buffer.size()));
    const int scale = std::max(1, style.scale);
    for (int q = 0; q < quads; ++q) {
        // Each vertex is x, y, z (float) + 4 colour bytes; a quad's corners 0 and 2 are opposite.
        float v0[2], v2[2];
        std::memcpy(v0, buffer.data() + (q * 4 + 0) * 16, sizeof v0);
        std::memcpy(v2, buffer.data() + (q * 4 + 2) * 16, sizeof v2);
        const int x0 = x + static_cast<int>(std::lround(std::min(v0[0], v2[0]) * scale));
        const int x1 = x + static_cast<int>(std::lround(std::max(v0[0], v2[0]) * scale));
        const int y0 = y + static_cast<int>(std::lround(std::min(v0[1], v2[1]) * scale));
        const int y1 = y + static_cast<int>(std::lround(std::max(v0[1], v2[1]) * scale));
        for (int py = std::max(0, y0); py < std::min(image.height, y1); ++py)
            for (int px = std::max(0, x0); px < std::min(image.width, x1); ++px)
                std::memcpy(image.at(px, py), style.color.data(), 4);
    }
}

}  // namespace partasm::pipeline
