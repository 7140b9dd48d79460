// Loading OpenBLAS at run time (dlopen) with kernels chosen from the CPU's flags, and sgemm through
// it.
#include "model/engine/blas.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include <atomic>
#include <cstdlib>
#include <mutex>
#include <string>

#include "io/error.h"

namespace partasm::model::blas {

namespace {

// cblas.h's values (CBLAS_ORDER / CBLAS_TRANSPOSE).
constexpr int kRowMajor = 101, kNoTrans = 111, kTrans = 112;
using SgemmFn = void (*)(int, int, int, int, int, int, float, const float*, int, const float*, int,
                         float, float*, int);
using SetThreadsFn = void (*)(int);
using CoreNameFn = char* (*)();

struct Api {
    SgemmFn sgemm = nullptr;
    CoreNameFn core_name = nullptr;
};

std::atomic<std::uint64_t> flops{0};

Api load() {
    if (!std::getenv("OPENBLAS_NUM_THREADS")) setenv("OPENBLAS_NUM_THREADS", "1", 1);
#if defined(__x86_64__)
    __builtin_cpu_init();
    if (!std::getenv("OPENBLAS_CORETYPE") && __builtin_cpu_supports("avx512f") &&
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512vl"))
        setenv("OPENBLAS_CORETYPE", "SkylakeX", 1);
#endif
    void* h = dlopen("libopenblas.so.0", RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char* why = dlerror();
        throw Error(
            ErrorKind::model,
            fmt::format("libopenblas.so.0: cannot be loaded ({}); the inference engine needs "
                        "OpenBLAS (Debian: libopenblas0)",
                        why ? why : "?"));
    }
    Api api;
    api.sgemm = reinterpret_cast<SgemmFn>(dlsym(h, "cblas_sgemm"));
    if (!api.sgemm) throw Error(ErrorKind::model, "libopenblas.so.0: no cblas_sgemm");
    api.core_name = reinterpret_cast<CoreNameFn>(dlsym(h, "openblas_get_corename"));
    // Already loaded with more threads (a process that links libtorch): one thread per call.
    if (auto set = reinterpret_cast<SetThreadsFn>(dlsym(h, "openblas_set_num_threads"))) set(1);
    return api;
}

const Api& api() {
    static std::once_flag once;
    static Api a;
    static std::string failure;
    std::call_once(once, [] {
        try {
            a = load();
        } catch (const Error& e) {
            failure = e.what();
        }
    });
    if (!a.sgemm) throw Error(ErrorKind::model, failure);
    return a;
}

}  // namespace

void ensure_loaded() { api(); }

std::uint64_t sgemm_flops() { return flops.load(std::memory_order_relaxed); }

std::string kernel_name() {
    const char* name = api().core_name ? api().core_name() : nullptr;
    return name && *name ? std::string(name) : std::string("unknown");
}

void sgemm_row_major(bool trans_a, bool trans_b, int m, int n, int k, float alpha, const float* a,
                     int lda, const float* b, int ldb, float beta, float* c, int ldc) {
    flops.fetch_add(2ull * std::uint64_t(m) * std::uint64_t(n) * std::uint64_t(k),
                    std::memory_order_relaxed);
    api().sgemm(kRowMajor, trans_a ? kTrans : kNoTrans, trans_b ? kTrans : kNoTrans, m, n, k, alpha,
                a, lda, b, ldb, beta, c, ldc);
}

}  // namespace partasm::model::blas
