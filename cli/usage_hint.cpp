// Usage-error messages (cli/usage_hint.h).
#include "cli/usage_hint.h"

#include <algorithm>
#include <cstddef>

namespace partasm::cli {

namespace {

// Levenshtein distance, one row at a time.
std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = up;
        }
    }
    return row[b.size()];
}

}  // namespace

std::string nearest_name(const std::string& name, const std::vector<std::string>& known) {
    std::string best;
    std::size_t best_d = std::max<std::size_t>(2, name.size() / 3) + 1;
    for (const std::string& k : known) {
        const std::size_t d = edit_distance(name, k);
        if (d < best_d) {
            best_d = d;
            best = k;
        }
    }
    return best;
}

std::string usage_error_message(const std::string& parser_message, const std::string& given,
                                const std::vector<std::string>& commands) {
    const bool known = std::find(commands.begin(), commands.end(), given) != commands.end();
    if (!given.empty() && !known) {
        const std::string near = nearest_name(given, commands);
        return "unknown command '" + given + "'" +
               (near.empty() ? std::string() : "; did you mean '" + near + "'?") +
               " (see partasm --help)";
    }
    return parser_message +
           (known ? " (see partasm " + given + " --help)" : " (see partasm --help)");
}

}  // namespace partasm::cli
