// OpenBLAS for the inference engine, loaded at run time (dlopen) the first time an engine is
// built, so that commands without a network never load it and the engine can pick its kernels:
// OpenBLAS 0.3.21 (Debian 12) detects AMD Zen 4 as Haswell (AVX2) although it has AVX-512; when
// the CPU has AVX-512 (F, BW, DQ, VL) and OPENBLAS_CORETYPE is unset, the engine sets it to
// SkylakeX before loading (PointNet 1.7x faster on the build machine, docs/benchmarks.md).
// OPENBLAS_NUM_THREADS defaults to 1: the engine parallelises with TBB.
#pragma once

#include <cstdint>
#include <string>

namespace partasm::model::blas {

/// Y = alpha * op(A) op(B) + beta * Y, row-major (cblas_sgemm with CblasRowMajor).
void sgemm_row_major(bool trans_a, bool trans_b, int m, int n, int k, float alpha, const float* a,
                     int lda, const float* b, int ldb, float beta, float* c, int ldc);

/// Floating-point operations of every sgemm_row_major call of the process so far (2 m n k each;
/// relaxed atomic, any thread): what benchmarks divide by time to compare against the GEMM peak.
std::uint64_t sgemm_flops();

/// The kernel family OpenBLAS runs (openblas_get_corename(): "Haswell", "SkylakeX", ...), or
/// "unknown" when the library does not say. Loads OpenBLAS.
std::string kernel_name();

/// Loads OpenBLAS now (idempotent, thread-safe). Throws Error(model) when it cannot be loaded (exit 3: the installation, not an input).
void ensure_loaded();

}  // namespace partasm::model::blas
