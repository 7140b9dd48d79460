// Java .properties files (java.util.Properties.load), as Sweet Home 3D's furniture catalogs use.
#pragma once

#include <map>
#include <string>
#include <string_view>

namespace partasm::io {

/// Parses a .properties file into key -> value, both UTF-8.
///
/// Follows java.util.Properties.load(Reader): lines starting (after blanks) with '#' or '!' are
/// comments; a key ends at the first unescaped '=', ':' or blank, and blanks around the separator
/// are skipped; a line ending in an odd number of backslashes continues on the next line (whose
/// leading blanks are dropped); escapes \t \n \r \f \uXXXX (UTF-16, surrogate pairs joined), and
/// '\' before any other character stands for that character. A later key replaces an earlier one.
/// Bytes: UTF-8 when the whole file is valid UTF-8, else ISO-8859-1 (what Java 9's
/// PropertyResourceBundle does, and how Sweet Home 3D reads its catalogs).
///
/// Throws Error(format) "<name>:<line>: ..." for a malformed \u escape; `name` is only used in
/// messages.
std::map<std::string, std::string> parse_properties(std::string_view bytes,
                                                    const std::string& name);

}  // namespace partasm::io
