#include "io/image.h"

#include <gtest/gtest.h>

#include "io/error.h"
#include "tests/support/test_support.h"

namespace partasm::io {
namespace {

Image gradient(int w, int h) {
    Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            std::uint8_t* p = img.at(x, y);
            p[0] = static_cast<std::uint8_t>(x * 7);
            p[1] = static_cast<std::uint8_t>(y * 5);
            p[2] = static_cast<std::uint8_t>(x * y);
            p[3] = static_cast<std::uint8_t>(255 - x);
        }
    return img;
}

TEST(ImagePng, WriteReadRoundTripIsExact) {
    test::TempDir dir;
    const Image img = gradient(33, 17);
    const std::string path = (dir / "g.png").string();
    write_png(img, path);
    const Image back = read_png(path);
    EXPECT_EQ(back.width, 33);
    EXPECT_EQ(back.height, 17);
    EXPECT_TRUE(back.pixels == img.pixels);
}

TEST(ImagePng, EncodingIsDeterministic) {
    const Image img = gradient(64, 64);
    EXPECT_EQ(encode_png(img), encode_png(img));
    EXPECT_EQ(encode_png(img).substr(1, 3), "PNG");
}

TEST(ImagePng, ErrorsNameTheFile) {
    test::TempDir dir;
    try {
        read_png((dir / "missing.png").string());
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::input);
    }
    test::write_text(dir / "bad.png", "not a png at all");
    try {
        read_png((dir / "bad.png").string());
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
        EXPECT_NE(std::string(e.what()).find("bad.png"), std::string::npos) << e.what();
    }
    EXPECT_THROW(write_png(gradient(2, 2), (dir / "no_such_dir" / "x.png").string()), Error);
    EXPECT_THROW(encode_png(Image{}), Error);
}

TEST(ImageBlit, ClipsAtTheBorders) {
    Image dst(4, 4, {0, 0, 0, 255});
    const Image src(3, 3, {9, 9, 9, 255});
    blit(dst, src, 2, -1);
    EXPECT_EQ(dst.at(2, 0)[0], 9);
    EXPECT_EQ(dst.at(3, 1)[0], 9);
    EXPECT_EQ(dst.at(1, 0)[0], 0);
    EXPECT_EQ(dst.at(2, 2)[0], 0);
}

}  // namespace
}  // namespace partasm::io
