// RGBA images: blits, PNG encoding and decoding.
#include "io/image.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "io/atomic_file.h"
#include "io/error.h"

// stb is compiled into this file only, with internal linkage, so that no other library's copy
// of stb can clash with it.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_FAILURE_USERMSG
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace partasm::io {

Image::Image(int w, int h, std::array<std::uint8_t, 4> fill) : width(w), height(h) {
    PARTASM_ASSERT(w >= 0 && h >= 0, "negative image size");
    pixels.resize(pixel_count() * 4);
    for (std::size_t i = 0; i < pixel_count(); ++i) std::memcpy(&pixels[i * 4], fill.data(), 4);
}

void blit(Image& dst, const Image& src, int x, int y) {
    const int x0 = std::max(0, x), x1 = std::min(dst.width, x + src.width);
    if (x1 <= x0) return;
    for (int row = std::max(0, y); row < std::min(dst.height, y + src.height); ++row)
        std::memcpy(dst.at(x0, row), src.at(x0 - x, row - y),
                    static_cast<std::size_t>(x1 - x0) * 4);
}

namespace {

void append_bytes(void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                               static_cast<std::size_t>(size));
}

}  // namespace

std::string encode_png(const Image& image) {
    if (image.empty()) throw Error(ErrorKind::output, "cannot encode an empty image as PNG");
    PARTASM_ASSERT(image.pixels.size() == image.pixel_count() * 4, "image buffer size mismatch");
    std::string bytes;
    // stb's encoder is deterministic: its only settings are globals (compression level 8,
    // adaptive filters) that nothing in partasm changes, so the bytes depend on the pixels alone.
    if (!stbi_write_png_to_func(append_bytes, &bytes, image.width, image.height, 4,
                                image.pixels.data(), image.width * 4))
        throw Error(ErrorKind::output, "PNG encoding failed");
    return bytes;
}

Image decode_image(std::string_view bytes, const std::string& name) {
    if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
        throw Error(ErrorKind::format, name + ": not a readable image: too large");
    int w = 0, h = 0, channels = 0;
    stbi_uc* data = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                                          static_cast<int>(bytes.size()), &w, &h, &channels, 4);
    if (!data) {
        const char* why = stbi_failure_reason();
        throw Error(ErrorKind::format,
                    name + ": not a readable image: " + (why ? why : "unknown reason"));
    }
    Image image;
    image.width = w;
    image.height = h;
    image.pixels.assign(data, data + static_cast<std::size_t>(w) * h * 4);
    stbi_image_free(data);
    return image;
}

void write_png(const Image& image, const std::string& path) {
    const std::string bytes = with_context(path, [&] { return encode_png(image); });
    write_file_atomic(path, bytes);
}

Image read_png(const std::string& path) { return decode_image(read_file(path), path); }

}  // namespace partasm::io
