// The TBB thread pool that the pipeline's parallel stages run on.
#pragma once

namespace partasm::pipeline {

/// Limits every TBB parallel stage to n worker threads (0 = all cores). Process-wide; the
/// last call wins. Results of partasm stages never depend on it.
void set_thread_count(int n);

/// The current limit (the number of cores when unset or 0).
int thread_count();

}  // namespace partasm::pipeline
