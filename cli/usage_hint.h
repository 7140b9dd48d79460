// The one line a usage error ends with: an unknown command named with the nearest known one, a
// bad option pointed to its subcommand's --help.
#pragma once

#include <string>
#include <vector>

namespace partasm::cli {

/// The known name closest to `name` by edit distance, or empty when none is within
/// max(2, |name| / 3) edits (a guess that far off would mislead).
std::string nearest_name(const std::string& name, const std::vector<std::string>& known);

/// The message of a command-line error. `given` is the first word that is not an option (the
/// subcommand as typed, or empty). Unknown command: "unknown command 'assembel'; did you mean
/// 'assemble'? (see partasm --help)"; otherwise CLI11's message followed by "(see partasm
/// <command> --help)" or "(see partasm --help)".
std::string usage_error_message(const std::string& parser_message, const std::string& given,
                                const std::vector<std::string>& commands);

}  // namespace partasm::cli
