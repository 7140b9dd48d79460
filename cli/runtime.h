// Process-wide settings taken from the global options (thread pools of TBB and libtorch).
#pragma once

#include "cli/command.h"

namespace partasm::cli {

/// Applies --threads to every thread pool partasm uses. Call once, after parsing.
void apply_runtime(const GlobalOptions& global);

}  // namespace partasm::cli
