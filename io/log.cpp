// Logging set-up: spdlog on stderr at the level of -v / -q.
#include "io/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

namespace partasm::io {

void init_logging(int verbose, bool quiet) {
    auto logger = spdlog::get("partasm");
    if (!logger) logger = spdlog::stderr_color_mt("partasm");
    logger->set_pattern("partasm: %^%l%$: %v");
    spdlog::set_default_logger(logger);
    if (quiet)
        spdlog::set_level(spdlog::level::warn);
    else if (verbose >= 2)
        spdlog::set_level(spdlog::level::trace);
    else if (verbose == 1)
        spdlog::set_level(spdlog::level::debug);
    else
        spdlog::set_level(spdlog::level::info);
}

bool stderr_is_tty() { return ::isatty(STDERR_FILENO) == 1; }

}  // namespace partasm::io
