// Applying the global options to the process: the TBB and libtorch thread counts.
#include "cli/runtime.h"

#ifdef PARTASM_WITH_TORCH
#include "model/train/train.h"
#endif
#include "pipeline/batch/parallel.h"

namespace partasm::cli {

void apply_runtime(const GlobalOptions& global) {
    pipeline::set_thread_count(global.threads);  // TBB (geometry stages, the inference engine)
#ifdef PARTASM_WITH_TORCH
    model::set_thread_count(global.threads);  // libtorch intra-op threads (training, inference)
#endif
}

}  // namespace partasm::cli
