// Old option spellings kept for one release (issue 20: one meaning per option): a hidden option
// that writes the same variable as the new one and leaves a deprecation warning, printed once
// logging is set up (cli/main.cpp).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace partasm::cli {

/// Warnings noted while the command line was parsed, for main() to print.
inline std::vector<std::string>& deprecation_notes() {
    static std::vector<std::string> notes;
    return notes;
}

/// Declares `old_name` (e.g. "--out") as a hidden, deprecated spelling of `new_name` (e.g.
/// "--out-dir"): its value goes to `target`, with a warning "<command>: <old> is deprecated, use
/// <new>". The new option must not be ->required() (check `target` after parsing instead).
template <class T>
void add_deprecated_alias(CLI::App& app, const std::string& old_name, const std::string& new_name,
                          T& target) {
    const std::string where = app.get_name();
    app.add_option_function<T>(
           old_name,
           [&target, old_name, new_name, where](const T& v) {
               target = v;
               deprecation_notes().push_back(where + ": " + old_name + " is deprecated, use " +
                                             new_name);
           },
           "Deprecated spelling of " + new_name + " (kept for one release)")
        ->group("");
}

}  // namespace partasm::cli
