// Tests of io/text.h: names made valid UTF-8 without control characters.
#include "io/text.h"

#include <gtest/gtest.h>

namespace partasm::io {
namespace {

TEST(SanitizeName, KeepsValidNames) {
    EXPECT_EQ(sanitize_name("leg_2"), "leg_2");
    EXPECT_EQ(sanitize_name("Stuhl f\xC3\xBC\x72 K\xC3\xBC\x63he \xE2\x82\xAC \xF0\x9F\xAA\x91"),
              "Stuhl f\xC3\xBC\x72 K\xC3\xBC\x63he \xE2\x82\xAC \xF0\x9F\xAA\x91");
    EXPECT_EQ(sanitize_name(""), "");
}

TEST(SanitizeName, ReplacesInvalidBytesOneByOne) {
    EXPECT_EQ(sanitize_name("a\xFF"
                            "b"),
              "a\xEF\xBF\xBD"
              "b");
    EXPECT_EQ(sanitize_name("\xC3"), "\xEF\xBF\xBD");                  // truncated sequence
    EXPECT_EQ(sanitize_name("\xC0\xAF"), "\xEF\xBF\xBD\xEF\xBF\xBD");  // overlong '/'
    EXPECT_EQ(sanitize_name("\xED\xA0\x80"), "\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD");  // surrogate
    EXPECT_EQ(sanitize_name("\xF4\x90\x80\x80").substr(0, 3), "\xEF\xBF\xBD");  // past U+10FFFF
}

TEST(SanitizeName, ReplacesControlCharacters) {
    EXPECT_EQ(sanitize_name("a\nb\tc"), "a_b_c");
    EXPECT_EQ(sanitize_name("\x1b[31mred"), "_[31mred");
    EXPECT_EQ(sanitize_name(std::string("x\0y", 3)), "x_y");
    EXPECT_EQ(sanitize_name("\x7F\xC2\x85"), "__");  // DEL and U+0085 (C1)
    EXPECT_EQ(sanitize_name("partasm: error: forged\n"), "partasm: error: forged_");
}

}  // namespace
}  // namespace partasm::io
