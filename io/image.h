// Raster images: an 8-bit RGBA image type and PNG reading/writing (through stb_image and
// stb_image_write, which live only in io/image.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace partasm::io {

/// An 8-bit RGBA image, rows top to bottom, straight (not premultiplied) alpha, sRGB-encoded
/// colour as it goes to and comes from PNG files.
struct Image {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> pixels;  ///< width * height * 4 bytes, row-major, RGBA

    Image() = default;
    /// A width x height image filled with one RGBA value.
    Image(int width, int height, std::array<std::uint8_t, 4> fill = {0, 0, 0, 0});

    bool empty() const { return width <= 0 || height <= 0; }
    std::size_t pixel_count() const {
        return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    }
    /// Pointer to the 4 bytes of pixel (x, y); x right, y down from the top-left corner.
    /// Precondition: 0 <= x < width, 0 <= y < height.
    std::uint8_t* at(int x, int y) {
        return pixels.data() + (static_cast<std::size_t>(y) * width + x) * 4;
    }
    const std::uint8_t* at(int x, int y) const {
        return pixels.data() + (static_cast<std::size_t>(y) * width + x) * 4;
    }
};

/// Copies `src` into `dst` with its top-left corner at (x, y), clipped to dst. Replaces pixels
/// (no blending).
void blit(Image& dst, const Image& src, int x, int y);

/// Encodes an image as PNG bytes (RGBA, 8 bits per channel). The same image always gives the
/// same bytes. Throws Error(output) for an empty image.
std::string encode_png(const Image& image);

/// Decodes PNG (or any format stb_image reads: JPEG, BMP, TGA, ...) bytes into RGBA8; grey and
/// RGB inputs get alpha 255, 16-bit inputs are reduced to 8 bits. `name` prefixes error
/// messages. Throws Error(format) "<name>: not a readable image: <reason>".
Image decode_image(std::string_view bytes, const std::string& name);

/// Writes an image as a PNG file, atomically (io/atomic_file.h). Throws Error(output).
void write_png(const Image& image, const std::string& path);

/// Reads a PNG file (or JPEG/BMP/TGA: whatever decode_image reads) as RGBA8.
/// Throws Error(input) when the file cannot be read, Error(format) when it is not an image.
Image read_png(const std::string& path);

}  // namespace partasm::io
