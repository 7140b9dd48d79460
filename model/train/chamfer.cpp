// Nearest neighbours and the squared-distance Chamfer of REFERENCE.md (model/train/chamfer.h).
#include "model/train/chamfer.h"

#include <ATen/Config.h>
#include <ATen/Parallel.h>

#include <limits>

// at::parallel_for is expanded here; on libtorch's OpenMP backend it needs this file compiled
// with OpenMP, else it silently runs on one thread.
#if AT_PARALLEL_OPENMP && !defined(_OPENMP)
#error "model/train/chamfer.cpp must be compiled with -fopenmp (model/CMakeLists.txt)"
#endif

namespace partasm::model {
namespace {

// Elements of one distance block computed at a time (64 MB of floats).
constexpr std::int64_t kDistanceBlock = std::int64_t{1} << 24;

// CPU nearest neighbours by direct squared differences: 16 query points at a time against every
// candidate (the inner loop over the 16 queries vectorises: compare + blend; one candidate's
// broadcast serves 16 queries), candidates in SoA order. No M x n x m distance tensor is
// materialised, which is what makes the GEMM formulation memory-bound for the shape Chamfer
// (P n points per shape). Invalid candidates are moved far away. Rows in parallel through ATen's
// pool (OpenMP: this file must be compiled with -fopenmp, model/CMakeLists.txt).
constexpr int kTile = 16;

// The inner loop: 16 queries against m candidates. Compiled three times and chosen at load time
// from the CPU's own flags: AVX-512 (one 16-wide register per coordinate), AVX2 (two 8-wide) and
// baseline x86-64 (4-wide SSE). Each computes the same float operations in the same order, so
// the nearest indices do not depend on the CPU.
__attribute__((target_clones("avx512f", "avx2", "default"))) void nearest_tile(
    const float* qx, const float* qy, const float* qz, const float* px, const float* py,
    const float* pz, std::int64_t m, float* best, std::int32_t* idx) {
    for (std::int64_t j = 0; j < m; ++j) {
        const float x = px[j], y = py[j], z = pz[j];
        const auto jj = static_cast<std::int32_t>(j);
        for (int k = 0; k < kTile; ++k) {
            const float dx = qx[k] - x, dy = qy[k] - y, dz = qz[k] - z;
            const float d = dx * dx + dy * dy + dz * dz;
            const bool lt = d < best[k];
            best[k] = lt ? d : best[k];
            idx[k] = lt ? jj : idx[k];
        }
    }
}

void nearest_cpu(const float* a, const float* b, const bool* b_valid, std::int64_t M,
                 std::int64_t n, std::int64_t m, std::int64_t* out) {
    constexpr int K = kTile;
    constexpr float kFar = 1e18f;
    const std::int64_t tiles = (n + K - 1) / K;
    at::parallel_for(0, M * tiles, 16, [&](std::int64_t begin, std::int64_t end) {
        std::vector<float> bx(static_cast<std::size_t>(m)), by(bx.size()), bz(bx.size());
        std::int64_t row = -1;
        for (std::int64_t t = begin; t < end; ++t) {
            if (t / tiles != row) {
                row = t / tiles;
                const float* br = b + row * m * 3;
                for (std::int64_t j = 0; j < m; ++j) {
                    const bool ok = !b_valid || b_valid[row * m + j];
                    bx[j] = ok ? br[3 * j] : kFar;
                    by[j] = ok ? br[3 * j + 1] : kFar;
                    bz[j] = ok ? br[3 * j + 2] : kFar;
                }
            }
            const std::int64_t i0 = (t % tiles) * K;
            const int count = static_cast<int>(std::min<std::int64_t>(K, n - i0));
            const float* ar = a + (row * n + i0) * 3;
            float qx[K], qy[K], qz[K], best[K];
            std::int32_t idx[K];
            for (int k = 0; k < K; ++k) {
                const int kk = k < count ? k : 0;
                qx[k] = ar[3 * kk];
                qy[k] = ar[3 * kk + 1];
                qz[k] = ar[3 * kk + 2];
                best[k] = std::numeric_limits<float>::infinity();
                idx[k] = 0;
            }
            nearest_tile(qx, qy, qz, bx.data(), by.data(), bz.data(), m, best, idx);
            for (int k = 0; k < count; ++k) out[row * n + i0 + k] = idx[k];
        }
    });
}

}  // namespace

torch::Tensor masked_mean(const torch::Tensor& values, const torch::Tensor& valid) {
    if (!valid.defined()) return values.mean(-1);
    const torch::Tensor w = valid.to(values.scalar_type());
    return (values * w).sum(-1) / w.sum(-1).clamp_min(1.0);
}

torch::Tensor nearest_indices(const torch::Tensor& a_in, const torch::Tensor& b_in,
                              const torch::Tensor& b_valid_in) {
    torch::NoGradGuard no_grad;
    if (a_in.device().is_cpu() && b_in.size(1) < std::numeric_limits<std::int32_t>::max()) {
        const torch::Tensor a = a_in.detach().to(torch::kFloat32).contiguous();
        const torch::Tensor b = b_in.detach().to(torch::kFloat32).contiguous();
        const torch::Tensor bv =
            b_valid_in.defined() ? b_valid_in.to(torch::kBool).contiguous() : torch::Tensor();
        torch::Tensor out = torch::empty({a.size(0), a.size(1)}, torch::kInt64);
        if (a.numel() > 0 && b.size(1) > 0)
            nearest_cpu(a.data_ptr<float>(), b.data_ptr<float>(),
                        bv.defined() ? bv.data_ptr<bool>() : nullptr, a.size(0), a.size(1),
                        b.size(1), out.data_ptr<std::int64_t>());
        else
            out.zero_();
        return out;
    }
    return nearest_indices_gemm(a_in, b_in, b_valid_in);
}

torch::Tensor nearest_indices_gemm(const torch::Tensor& a, const torch::Tensor& b,
                                   const torch::Tensor& b_valid) {
    torch::NoGradGuard no_grad;
    const std::int64_t M = a.size(0), n = a.size(1), m = b.size(1);
    torch::Tensor out = torch::empty({M, n}, a.options().dtype(torch::kInt64));
    const torch::Tensor a2 = a.square().sum(-1, true);         // M x n x 1
    const torch::Tensor b2 = b.square().sum(-1).unsqueeze(1);  // M x 1 x m
    const torch::Tensor bt = b.transpose(1, 2);                // M x 3 x m
    torch::Tensor invalid;
    if (b_valid.defined()) invalid = b_valid.logical_not().unsqueeze(1);  // M x 1 x m
    const std::int64_t rows =
        std::max<std::int64_t>(1, std::min(n, kDistanceBlock / std::max<std::int64_t>(m, 1)));
    const std::int64_t per_chunk =
        std::max<std::int64_t>(1, kDistanceBlock / std::max<std::int64_t>(rows * m, 1));
    for (std::int64_t m0 = 0; m0 < M; m0 += per_chunk) {
        const std::int64_t m1 = std::min(M, m0 + per_chunk);
        for (std::int64_t r0 = 0; r0 < n; r0 += rows) {
            const std::int64_t r1 = std::min(n, r0 + rows);
            const torch::Tensor ac = a.slice(0, m0, m1).slice(1, r0, r1);
            // |a|^2 + |b|^2 - 2 a.b, one batched GEMM per block.
            torch::Tensor d =
                torch::baddbmm(a2.slice(0, m0, m1).slice(1, r0, r1) + b2.slice(0, m0, m1), ac,
                               bt.slice(0, m0, m1), 1.0, -2.0);
            if (invalid.defined())
                d.masked_fill_(invalid.slice(0, m0, m1), std::numeric_limits<float>::infinity());
            out.slice(0, m0, m1).slice(1, r0, r1).copy_(d.argmin(-1));
        }
    }
    return out;
}

torch::Tensor chamfer_distance(const torch::Tensor& a, const torch::Tensor& b,
                               const torch::Tensor& a_valid, const torch::Tensor& b_valid) {
    const torch::Tensor ab = nearest_indices(a, b, b_valid);  // M x n into b
    const torch::Tensor ba = nearest_indices(b, a, a_valid);  // M x m into a
    const torch::Tensor nb = b.gather(1, ab.unsqueeze(-1).expand({-1, -1, 3}));
    const torch::Tensor na = a.gather(1, ba.unsqueeze(-1).expand({-1, -1, 3}));
    const torch::Tensor da = (a - nb).square().sum(-1);  // M x n, gradient flows to a and b
    const torch::Tensor db = (b - na).square().sum(-1);
    return masked_mean(da, a_valid) + masked_mean(db, b_valid);
}

}  // namespace partasm::model
