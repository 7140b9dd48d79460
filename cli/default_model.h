// Where `partasm assemble` and `partasm eval` find the bundled default model, the template library
// (docs/assembly.md "The default model").
#pragma once

#include <string>

namespace partasm::cli {

/// The default model folder, the first of:
///   1. $PARTASM_DEFAULT_MODEL, when set;
///   2. <prefix>/share/partasm/models/default, prefix = the executable's folder's parent
///      (an installed partasm: <prefix>/bin/partasm);
///   3. <exe folder>/../assets/models/default (a build folder directly inside the source tree).
/// Throws Error(model) listing the places looked at when none holds a model.json.
std::string resolve_default_model();

}  // namespace partasm::cli
