#include "cli/runtime.h"

namespace partasm::cli {

void apply_runtime(const GlobalOptions& global) {
    // Thread pools register here as their libraries land (TBB in pipeline/, libtorch in model/).
    (void)global;
}

}  // namespace partasm::cli
