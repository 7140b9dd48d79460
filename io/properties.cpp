#include "io/properties.h"

#include <cstdint>

#include "io/error.h"

namespace partasm::io {

namespace {

bool is_valid_utf8(std::string_view s) {
    std::size_t i = 0;
    while (i < s.size()) {
        const auto c = static_cast<unsigned char>(s[i]);
        int extra = c < 0x80           ? 0
                    : (c >> 5) == 0x6  ? 1
                    : (c >> 4) == 0xE  ? 2
                    : (c >> 3) == 0x1E ? 3
                                       : -1;
        if (extra < 0 || (extra == 1 && c < 0xC2)) return false;
        if (i + static_cast<std::size_t>(extra) >= s.size() && extra > 0) return false;
        for (int k = 1; k <= extra; ++k)
            if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
        i += static_cast<std::size_t>(extra) + 1;
    }
    return true;
}

void append_utf8(std::string& out, std::uint32_t cp) {
    if (cp < 0x80) {
        out += static_cast<char>(cp);
    } else if (cp < 0x800) {
        out += static_cast<char>(0xC0 | (cp >> 6));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += static_cast<char>(0xE0 | (cp >> 12));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
        out += static_cast<char>(0xF0 | (cp >> 18));
        out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    }
}

std::string latin1_to_utf8(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (char c : s) append_utf8(out, static_cast<unsigned char>(c));
    return out;
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\f'; }

/// One logical line (continuations joined), with the line number it starts on.
struct LogicalLine {
    std::string text;
    std::size_t line_no = 0;
};

}  // namespace

std::map<std::string, std::string> parse_properties(std::string_view raw, const std::string& name) {
    const std::string text = is_valid_utf8(raw) ? std::string(raw) : latin1_to_utf8(raw);
    std::map<std::string, std::string> out;

    std::size_t pos = 0, line_no = 0;
    auto next_physical = [&](std::string& line) {
        if (pos >= text.size()) return false;
        std::size_t end = pos;
        while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
        line.assign(text, pos, end - pos);
        // "\r\n", "\n" and "\r" all end a line.
        if (end < text.size() && text[end] == '\r' && end + 1 < text.size() &&
            text[end + 1] == '\n')
            ++end;
        pos = end + 1;
        ++line_no;
        return true;
    };

    std::string physical;
    while (next_physical(physical)) {
        std::size_t b = 0;
        while (b < physical.size() && is_blank(physical[b])) ++b;
        if (b == physical.size()) continue;
        if (physical[b] == '#' || physical[b] == '!') continue;  // comments never continue
        LogicalLine logical{physical.substr(b), line_no};
        for (;;) {
            std::size_t slashes = 0;
            for (auto it = logical.text.rbegin(); it != logical.text.rend() && *it == '\\'; ++it)
                ++slashes;
            if (slashes % 2 == 0) break;
            logical.text.pop_back();
            if (!next_physical(physical)) break;
            std::size_t k = 0;
            while (k < physical.size() && is_blank(physical[k])) ++k;
            logical.text += physical.substr(k);
        }

        // Key up to the first unescaped separator; escapes are decoded in key and value alike.
        const std::string& s = logical.text;
        std::string key, value;
        std::string* target = &key;
        bool in_value = false;
        for (std::size_t i = 0; i < s.size(); ++i) {
            const char c = s[i];
            if (!in_value && (c == '=' || c == ':' || is_blank(c))) {
                in_value = true;
                target = &value;
                std::size_t j = i + 1;
                while (j < s.size() && is_blank(s[j])) ++j;
                if (c != '=' && c != ':' && j < s.size() && (s[j] == '=' || s[j] == ':')) ++j;
                while (j < s.size() && is_blank(s[j])) ++j;
                i = j - 1;
                continue;
            }
            if (c != '\\') {
                *target += c;
                continue;
            }
            if (++i >= s.size()) break;
            const char e = s[i];
            switch (e) {
                case 't': *target += '\t'; break;
                case 'n': *target += '\n'; break;
                case 'r': *target += '\r'; break;
                case 'f': *target += '\f'; break;
                case 'u': {
                    auto hex4 = [&](std::size_t at) -> std::uint32_t {
                        if (at + 4 > s.size())
                            throw Error(ErrorKind::format, name + ":" +
                                                               std::to_string(logical.line_no) +
                                                               ": malformed \\uXXXX escape");
                        std::uint32_t v = 0;
                        for (std::size_t k = at; k < at + 4; ++k) {
                            const char h = s[k];
                            v <<= 4;
                            if (h >= '0' && h <= '9')
                                v |= static_cast<std::uint32_t>(h - '0');
                            else if (h >= 'a' && h <= 'f')
                                v |= static_cast<std::uint32_t>(h - 'a' + 10);
                            else if (h >= 'A' && h <= 'F')
                                v |= static_cast<std::uint32_t>(h - 'A' + 10);
                            else
                                throw Error(ErrorKind::format, name + ":" +
                                                                   std::to_string(logical.line_no) +
                                                                   ": malformed \\uXXXX escape");
                        }
                        return v;
                    };
                    std::uint32_t cp = hex4(i + 1);
                    i += 4;
                    if (cp >= 0xD800 && cp < 0xDC00 && i + 2 < s.size() && s[i + 1] == '\\' &&
                        s[i + 2] == 'u') {
                        const std::uint32_t low = hex4(i + 3);
                        if (low >= 0xDC00 && low < 0xE000) {
                            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
                            i += 6;
                        }
                    }
                    if (cp >= 0xD800 && cp < 0xE000) cp = 0xFFFD;  // a lone surrogate
                    append_utf8(*target, cp);
                    break;
                }
                default: *target += e; break;
            }
        }
        out[key] = value;
    }
    return out;
}

}  // namespace partasm::io
