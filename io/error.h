// partasm::Error and PARTASM_ASSERT: how every layer reports failure.
//
// Runtime failures (bad input, failed processing, unwritable output) throw
// partasm::Error with a kind; each stage that rethrows adds context in front of
// the message, llama.cpp style:
//   "chair.glb: part 'leg_2': sampling: no surface hit"
// Only cli/ (-> exit code) and batch drivers (-> failure record) catch.
// Programming errors use PARTASM_ASSERT, which is always on and aborts with file:line.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace partasm {

/// What went wrong, which fixes the process exit code (docs/cli.md).
enum class ErrorKind {
    usage,     ///< bad command line or option value                 -> exit 1
    input,     ///< an input cannot be read (missing, empty, refused) -> exit 2
    format,    ///< an input (scene, data set, model file, checkpoint) is read but malformed,
               ///< out of range or over a limit                    -> exit 2
    geometry,  ///< processing failed on valid input                  -> exit 3
    model,     ///< inference failed (no default model installed, no BLAS, bad poses) -> exit 3
    output,    ///< an output cannot be written                       -> exit 4
};

/// Process exit code for an error kind: usage 1, input/format 2, geometry/model 3, output 4.
int exit_code(ErrorKind kind);

/// Short lower-case name of a kind ("input", "geometry", ...), for logs and failure records.
const char* to_string(ErrorKind kind);

/// The kind named by to_string(kind) (failure records read back from disk); nullopt for any other
/// text.
std::optional<ErrorKind> parse_error_kind(std::string_view name);

class Error : public std::runtime_error {
public:
    Error(ErrorKind kind, const std::string& message);

    ErrorKind kind() const { return kind_; }

    /// A copy of this error whose message is "<context>: <message>"; unchanged when the message
    /// starts with "<context>:" already (a file name is never said twice).
    Error with_context(std::string_view context) const;

private:
    ErrorKind kind_;
};

/// Runs f(); an Error thrown inside gets "<context>: " put in front of its message.
template <class F>
decltype(auto) with_context(std::string_view context, F&& f) {
    try {
        return f();
    } catch (const Error& e) {
        throw e.with_context(context);
    }
}

[[noreturn]] void assert_fail(const char* expr, const char* file, int line, const std::string& msg);

}  // namespace partasm

#define PARTASM_ASSERT(cond, msg)                                              \
    do {                                                                       \
        if (!(cond)) ::partasm::assert_fail(#cond, __FILE__, __LINE__, (msg)); \
    } while (0)
