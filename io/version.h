// Version of partasm and the git commit it was built from.
#pragma once

namespace partasm {

/// "0.1.0"
const char* version_string();
/// `git describe --always --dirty` at build time, or "unknown" outside a git checkout.
const char* git_hash();

}  // namespace partasm
