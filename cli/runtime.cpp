#include "cli/runtime.h"

#include "model/train.h"
#include "pipeline/parallel.h"

namespace partasm::cli {

void apply_runtime(const GlobalOptions& global) {
    pipeline::set_thread_count(global.threads);  // TBB (geometry stages)
    model::set_thread_count(global.threads);     // libtorch intra-op threads (training, inference)
}

}  // namespace partasm::cli
