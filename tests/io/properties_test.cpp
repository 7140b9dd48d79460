// Java .properties parsing (io/properties.h), as Sweet Home 3D catalogs are written.
#include "io/properties.h"

#include <gtest/gtest.h>

#include "io/error.h"

namespace partasm {
namespace {

TEST(ParseProperties, SeparatorsCommentsAndBlanks) {
    const auto p = io::parse_properties(
        "# comment\n! also a comment\n\n  a=1\nb : 2\nc 3\nd\te=4\nempty=\nkey\\ with\\=sep=v\n",
        "t");
    EXPECT_EQ(p.at("a"), "1");
    EXPECT_EQ(p.at("b"), "2");
    EXPECT_EQ(p.at("c"), "3");
    EXPECT_EQ(p.at("d"), "e=4");
    EXPECT_EQ(p.at("empty"), "");
    EXPECT_EQ(p.at("key with=sep"), "v");
    EXPECT_EQ(p.count("# comment"), 0u);
}

TEST(ParseProperties, ContinuationLinesDropLeadingBlanks) {
    const auto p =
        io::parse_properties("name#2=Desk \\\n    lamp\r\nx=a\\\\\ny=1\\\r\n  2\\\n", "t");
    EXPECT_EQ(p.at("name#2"), "Desk lamp");
    EXPECT_EQ(p.at("x"), "a\\");  // an even number of backslashes does not continue
    EXPECT_EQ(p.at("y"), "12");   // a continuation at the end of the file ends the value
}

TEST(ParseProperties, EscapesAndUnicode) {
    const auto p =
        io::parse_properties("a=tab\\there\\nnl\nb=Bill 10\\u20ac\nc=\\uD83D\\uDE00\nd=\\q\n", "t");
    EXPECT_EQ(p.at("a"), "tab\there\nnl");
    EXPECT_EQ(p.at("b"), "Bill 10\xE2\x82\xAC");
    EXPECT_EQ(p.at("c"), "\xF0\x9F\x98\x80");  // a surrogate pair is one code point
    EXPECT_EQ(p.at("d"), "q");
}

TEST(ParseProperties, Latin1WhenNotUtf8) {
    // KatorLegaz's catalog: "Copyright \xA9 2003" in ISO-8859-1.
    const auto latin = io::parse_properties(std::string("license=Copyright \xA9 2003\n"), "t");
    EXPECT_EQ(latin.at("license"), "Copyright \xC2\xA9 2003");
    const auto utf8 = io::parse_properties(std::string("license=Copyright \xC2\xA9 2003\n"), "t");
    EXPECT_EQ(utf8.at("license"), "Copyright \xC2\xA9 2003");
}

TEST(ParseProperties, MalformedUnicodeEscapeIsFormatError) {
    try {
        io::parse_properties("a=1\nb=\\u12G4\n", "cat.properties");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
        EXPECT_NE(std::string(e.what()).find("cat.properties:2"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace partasm
