// Text that comes from input files (node, mesh, material and part names): made valid UTF-8 and
// free of control characters once, at import, so that every command prints, writes as JSON and
// exports the same names (docs/cli.md "Names from input files").
#pragma once

#include <string>
#include <string_view>

namespace partasm::io {

/// The name as partasm keeps it: each byte that is not part of a valid UTF-8 sequence (overlong
/// forms, surrogates and code points past U+10FFFF included) becomes U+FFFD, and each control
/// character (U+0000-U+001F, U+007F-U+009F: newlines, tabs, escape sequences) becomes '_'.
/// Valid names without control characters are returned unchanged.
std::string sanitize_name(std::string_view text);

}  // namespace partasm::io
