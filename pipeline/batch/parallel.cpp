// The process-wide TBB thread limit.
#include "pipeline/batch/parallel.h"

#include <tbb/global_control.h>
#include <tbb/info.h>

#include <memory>
#include <mutex>

namespace partasm::pipeline {

namespace {

std::mutex g_mutex;
std::unique_ptr<tbb::global_control> g_control;  // kept alive: the limit lasts as long as it does
int g_threads = 0;

}  // namespace

void set_thread_count(int n) {
    std::lock_guard lock(g_mutex);
    g_control.reset();
    g_threads = n > 0 ? n : 0;
    if (g_threads > 0)
        g_control = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(g_threads));
}

int thread_count() {
    std::lock_guard lock(g_mutex);
    return g_threads > 0 ? g_threads : tbb::info::default_concurrency();
}

}  // namespace partasm::pipeline
