// Logging set-up. Logs go to stderr (spdlog), results to stdout, so commands pipe.
//
// Levels: error (always), warn (always unless silenced), info (default: one line per stage or
// per batch summary), debug (-v: per-item detail), trace (-vv: internals).
#pragma once

namespace partasm::io {

/// Configures the default logger on stderr. verbose: 0 info, 1 debug, >=2 trace; quiet: warn.
void init_logging(int verbose, bool quiet);

/// Whether stderr is a terminal (progress bars are drawn only then).
bool stderr_is_tty();

}  // namespace partasm::io
