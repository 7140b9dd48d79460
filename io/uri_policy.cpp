// Deciding whether a reference inside a model file (buffer, image, material library) may be read.
#include "io/uri_policy.h"

#include <cctype>
#include <filesystem>

#include "io/error.h"

namespace partasm::io {

namespace fs = std::filesystem;

bool is_data_uri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

std::string percent_decode(const std::string& uri) {
    std::string out;
    out.reserve(uri.size());
    auto hex = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    };
    for (std::size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '%' && i + 2 < uri.size()) {
            const int a = hex(uri[i + 1]), b = hex(uri[i + 2]);
            if (a >= 0 && b >= 0) {
                out += static_cast<char>(a * 16 + b);
                i += 2;
                continue;
            }
        }
        out += uri[i];
    }
    return out;
}

namespace {

bool has_scheme(const std::string& uri) {
    // RFC 3986: scheme = ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":"; a one-letter scheme is
    // taken as a Windows drive ("C:"), which is absolute, and refused as well.
    const auto colon = uri.find(':');
    if (colon == std::string::npos || colon == 0) return false;
    for (std::size_t i = 0; i < colon; ++i) {
        const unsigned char c = static_cast<unsigned char>(uri[i]);
        if (!(std::isalnum(c) || c == '+' || c == '-' || c == '.')) return false;
    }
    return std::isalpha(static_cast<unsigned char>(uri[0])) != 0;
}

}  // namespace

std::string resolve_reference(const std::string& referencing_file, const std::string& uri,
                              const std::string& what) {
    auto refuse = [&](const std::string& why) -> Error {
        return Error(ErrorKind::input,
                     referencing_file + ": " + what + " uri '" + uri + "' " + why + " (refused)");
    };
    if (uri.empty()) throw refuse("is empty");
    const std::string path = percent_decode(uri);
    if (has_scheme(path))
        throw refuse("has a scheme; only relative paths and data: URIs are allowed");
    if (path.front() == '/' || path.front() == '\\') throw refuse("is an absolute path");
    if (path.find('\\') != std::string::npos) throw refuse("contains a backslash");
    if (path.find('\0') != std::string::npos) throw refuse("contains a NUL byte");

    const fs::path base = fs::absolute(fs::path(referencing_file)).parent_path().lexically_normal();
    const fs::path rel = fs::path(path).lexically_normal();
    if (rel.empty() || *rel.begin() == "..") throw refuse("points outside the input's folder");
    const fs::path full = (base / rel).lexically_normal();
    // Follow symbolic links where the target exists, so that a link cannot lead outside either.
    std::error_code ec;
    const fs::path real_base = fs::weakly_canonical(base, ec);
    const fs::path real_full = fs::weakly_canonical(full, ec);
    if (!ec) {
        const fs::path inside = real_full.lexically_relative(real_base);
        if (inside.empty() || *inside.begin() == "..")
            throw refuse("points outside the input's folder");
    }
    return full.string();
}

}  // namespace partasm::io
