#include "cli/runtime.h"

#include "pipeline/parallel.h"

namespace partasm::cli {

void apply_runtime(const GlobalOptions& global) {
    // Thread pools register here as their libraries land (TBB in pipeline/, libtorch in model/).
    pipeline::set_thread_count(global.threads);
}

}  // namespace partasm::cli
