// Error kinds, their exit codes and names, and the always-on assertion.
#include "io/error.h"

#include <cstdio>
#include <cstdlib>

namespace partasm {

int exit_code(ErrorKind kind) {
    switch (kind) {
        case ErrorKind::usage: return 1;
        case ErrorKind::input:
        case ErrorKind::format: return 2;
        case ErrorKind::geometry:
        case ErrorKind::model: return 3;
        case ErrorKind::output: return 4;
    }
    return 3;
}

const char* to_string(ErrorKind kind) {
    switch (kind) {
        case ErrorKind::usage: return "usage";
        case ErrorKind::input: return "input";
        case ErrorKind::format: return "format";
        case ErrorKind::geometry: return "geometry";
        case ErrorKind::model: return "model";
        case ErrorKind::output: return "output";
    }
    return "unknown";
}

std::optional<ErrorKind> parse_error_kind(std::string_view name) {
    for (ErrorKind k : {ErrorKind::usage, ErrorKind::input, ErrorKind::format, ErrorKind::geometry,
                        ErrorKind::model, ErrorKind::output})
        if (name == to_string(k)) return k;
    return std::nullopt;
}

Error::Error(ErrorKind kind, const std::string& message)
    : std::runtime_error(message), kind_(kind) {}

Error Error::with_context(std::string_view context) const {
    std::string msg(context);
    msg += ": ";
    // A message that names the context already (an importer's "<file>: ..." or "<file>:31: ...")
    // keeps it once.
    if (std::string_view(what()).substr(0, context.size() + 1) == msg.substr(0, msg.size() - 1))
        return *this;
    msg += what();
    return Error(kind_, msg);
}

void assert_fail(const char* expr, const char* file, int line, const std::string& msg) {
    std::fprintf(stderr, "partasm: internal error: %s:%d: assertion '%s' failed: %s\n", file, line,
                 expr, msg.c_str());
    std::fflush(stderr);
    std::abort();
}

}  // namespace partasm
