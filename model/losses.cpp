// Losses, paper III-C, with the conventions of REFERENCE.md (squared distances, means over points
// and over real parts as in DGL-Net's code).
#include <ATen/Parallel.h>

#include <limits>
#include <vector>

#include "model/matching.h"
#include "model/nn.h"

namespace partasm::model {
namespace {

torch::Tensor cross3(const torch::Tensor& a, const torch::Tensor& b) {
    const torch::Tensor a0 = a.select(-1, 0), a1 = a.select(-1, 1), a2 = a.select(-1, 2);
    const torch::Tensor b0 = b.select(-1, 0), b1 = b.select(-1, 1), b2 = b.select(-1, 2);
    return torch::stack({a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0}, -1);
}

// Elements of one distance block computed at a time (64 MB of floats).
constexpr std::int64_t kDistanceBlock = std::int64_t{1} << 24;

torch::Tensor masked_mean(const torch::Tensor& values, const torch::Tensor& valid) {
    if (!valid.defined()) return values.mean(-1);
    const torch::Tensor w = valid.to(values.scalar_type());
    return (values * w).sum(-1) / w.sum(-1).clamp_min(1.0);
}

}  // namespace

torch::Tensor quaternion_rotate(const torch::Tensor& q, const torch::Tensor& points) {
    // v' = v + 2w (u x v) + 2 u x (u x v), q = (w, u).
    const torch::Tensor w = q.narrow(-1, 0, 1).unsqueeze(-2);
    const torch::Tensor u = q.narrow(-1, 1, 3).unsqueeze(-2);
    const torch::Tensor uv = cross3(u, points);
    return points + 2.0 * w * uv + 2.0 * cross3(u, uv);
}

torch::Tensor transform_points(const torch::Tensor& poses, const torch::Tensor& points) {
    return quaternion_rotate(poses.narrow(-1, 3, 4), points) + poses.narrow(-1, 0, 3).unsqueeze(-2);
}

torch::Tensor identity_poses(torch::IntArrayRef leading, const torch::TensorOptions& options) {
    std::vector<std::int64_t> sizes(leading.begin(), leading.end());
    sizes.push_back(7);
    torch::Tensor p = torch::zeros(sizes, options);
    p.select(-1, 3).fill_(1.0);
    return p;
}

namespace {

// CPU nearest neighbours by direct squared differences: 8 query points at a time against every
// candidate (the inner loop over the 8 queries vectorises: compare + blend), candidates in SoA
// order. No M x n x m distance tensor is materialised, which is what makes the GEMM formulation
// memory-bound for the shape Chamfer (P n points per shape). Invalid candidates are moved far
// away. Rows in parallel through ATen's pool.
constexpr int kTile = 8;

// The inner loop: 8 queries against m candidates. Compiled twice (AVX2 and baseline x86-64,
// chosen at load time by the CPU), since the baseline build has only 4-wide SSE.
__attribute__((target_clones("avx2", "default"))) void nearest_tile(
    const float* qx, const float* qy, const float* qz, const float* px, const float* py, const float* pz,
    std::int64_t m, float* best, std::int32_t* idx) {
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

void nearest_cpu(const float* a, const float* b, const bool* b_valid, std::int64_t M, std::int64_t n, std::int64_t m,
                 std::int64_t* out) {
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

torch::Tensor nearest_indices(const torch::Tensor& a_in, const torch::Tensor& b_in, const torch::Tensor& b_valid_in) {
    torch::NoGradGuard no_grad;
    if (a_in.device().is_cpu() && b_in.size(1) < std::numeric_limits<std::int32_t>::max()) {
        const torch::Tensor a = a_in.detach().to(torch::kFloat32).contiguous();
        const torch::Tensor b = b_in.detach().to(torch::kFloat32).contiguous();
        const torch::Tensor bv = b_valid_in.defined() ? b_valid_in.to(torch::kBool).contiguous() : torch::Tensor();
        torch::Tensor out = torch::empty({a.size(0), a.size(1)}, torch::kInt64);
        if (a.numel() > 0 && b.size(1) > 0)
            nearest_cpu(a.data_ptr<float>(), b.data_ptr<float>(), bv.defined() ? bv.data_ptr<bool>() : nullptr,
                        a.size(0), a.size(1), b.size(1), out.data_ptr<std::int64_t>());
        else
            out.zero_();
        return out;
    }
    return nearest_indices_gemm(a_in, b_in, b_valid_in);
}

torch::Tensor nearest_indices_gemm(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& b_valid) {
    torch::NoGradGuard no_grad;
    const std::int64_t M = a.size(0), n = a.size(1), m = b.size(1);
    torch::Tensor out = torch::empty({M, n}, a.options().dtype(torch::kInt64));
    const torch::Tensor a2 = a.square().sum(-1, true);              // M x n x 1
    const torch::Tensor b2 = b.square().sum(-1).unsqueeze(1);       // M x 1 x m
    const torch::Tensor bt = b.transpose(1, 2);                     // M x 3 x m
    torch::Tensor invalid;
    if (b_valid.defined()) invalid = b_valid.logical_not().unsqueeze(1);  // M x 1 x m
    const std::int64_t rows = std::max<std::int64_t>(1, std::min(n, kDistanceBlock / std::max<std::int64_t>(m, 1)));
    const std::int64_t per_chunk = std::max<std::int64_t>(1, kDistanceBlock / std::max<std::int64_t>(rows * m, 1));
    for (std::int64_t m0 = 0; m0 < M; m0 += per_chunk) {
        const std::int64_t m1 = std::min(M, m0 + per_chunk);
        for (std::int64_t r0 = 0; r0 < n; r0 += rows) {
            const std::int64_t r1 = std::min(n, r0 + rows);
            const torch::Tensor ac = a.slice(0, m0, m1).slice(1, r0, r1);
            // |a|^2 + |b|^2 - 2 a.b, one batched GEMM per block.
            torch::Tensor d = torch::baddbmm(a2.slice(0, m0, m1).slice(1, r0, r1) + b2.slice(0, m0, m1), ac,
                                             bt.slice(0, m0, m1), 1.0, -2.0);
            if (invalid.defined()) d.masked_fill_(invalid.slice(0, m0, m1), std::numeric_limits<float>::infinity());
            out.slice(0, m0, m1).slice(1, r0, r1).copy_(d.argmin(-1));
        }
    }
    return out;
}

torch::Tensor chamfer_distance(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& a_valid,
                               const torch::Tensor& b_valid) {
    const torch::Tensor ab = nearest_indices(a, b, b_valid);  // M x n into b
    const torch::Tensor ba = nearest_indices(b, a, a_valid);  // M x m into a
    const torch::Tensor nb = b.gather(1, ab.unsqueeze(-1).expand({-1, -1, 3}));
    const torch::Tensor na = a.gather(1, ba.unsqueeze(-1).expand({-1, -1, 3}));
    const torch::Tensor da = (a - nb).square().sum(-1);  // M x n, gradient flows to a and b
    const torch::Tensor db = (b - na).square().sum(-1);
    return masked_mean(da, a_valid) + masked_mean(db, b_valid);
}

LossTerms pose_losses(const torch::Tensor& pred, const torch::Tensor& gt, const torch::Tensor& points,
                      const torch::Tensor& mask, std::int64_t shape_points) {
    const std::int64_t B = pred.size(0), P = pred.size(1), n = points.size(2);
    LossTerms t;
    // Translation: |t - t*|^2 per part (paper eq. 3), averaged over real parts.
    const torch::Tensor dt = (pred.narrow(-1, 0, 3) - gt.narrow(-1, 0, 3)).square().sum(-1);
    t.translation = masked_mean(dt, mask);

    // Rotation: Chamfer between the part's points under predicted and true rotation (eq. 4);
    // evaluated on the real parts only, then scattered back.
    const torch::Tensor rows = mask.reshape({-1}).nonzero().squeeze(1);
    const torch::Tensor flat_pts = points.reshape({B * P, n, 3}).index_select(0, rows);
    const torch::Tensor rp = quaternion_rotate(pred.reshape({B * P, 7}).index_select(0, rows).narrow(-1, 3, 4), flat_pts);
    const torch::Tensor rg = quaternion_rotate(gt.reshape({B * P, 7}).index_select(0, rows).narrow(-1, 3, 4), flat_pts);
    const torch::Tensor cd = chamfer_distance(rp, rg);
    const torch::Tensor per_part = torch::zeros({B * P}, cd.options()).index_add(0, rows, cd).reshape({B, P});
    t.rotation = masked_mean(per_part, mask);

    // Shape: Chamfer between the assembled shapes (eq. 5), real parts' points only.
    const std::int64_t k = shape_points > 0 ? std::min(shape_points, n) : n;
    const torch::Tensor shape_pts = k == n ? points : points.narrow(2, 0, k);
    const torch::Tensor sp = transform_points(pred, shape_pts).reshape({B, P * k, 3});
    const torch::Tensor sg = transform_points(gt, shape_pts).reshape({B, P * k, 3});
    const torch::Tensor valid = mask.unsqueeze(-1).expand({B, P, k}).reshape({B, P * k});
    t.shape = chamfer_distance(sp, sg, valid, valid);
    return t;
}

ObjectiveResult min_of_n_objective(const std::vector<torch::Tensor>& layer_poses, const Batch& rep,
                                   std::int64_t samples, const ObjectiveOptions& o) {
    torch::Tensor total;
    for (const torch::Tensor& pred : layer_poses) {
        // Matching per layer: each refinement step is compared with its own best slot order.
        const torch::Tensor perm =
            match_assignment(pred, rep.poses, rep.points, rep.equivalence, rep.mask, o.match_points);
        const torch::Tensor term =
            pose_losses(pred, gather_slots(rep.poses, perm), rep.points, rep.mask, o.shape_points).total(o.weights);
        total = total.defined() ? total + term : term;
    }
    const std::int64_t B = rep.size() / samples;
    // Min-of-N (paper eq. 2): the minimum over noise samples of the loss summed over layers.
    auto [best, index] = total.reshape({samples, B}).min(0);
    return {best.mean(), best, index};
}

// ---- tensors: matching predictions to ground-truth slots ---------------------------------------



torch::Tensor match_assignment(const torch::Tensor& pred, const torch::Tensor& gt, const torch::Tensor& points,
                               const torch::Tensor& equivalence, const torch::Tensor& mask, int match_points) {
    torch::NoGradGuard no_grad;
    const std::int64_t B = pred.size(0), P = pred.size(1);
    torch::Tensor perm = torch::arange(P, torch::kInt64).unsqueeze(0).repeat({B, 1});
    const torch::Tensor eq = equivalence.to(torch::kCPU);
    const torch::Tensor mk = mask.to(torch::kCPU);
    auto eqa = eq.accessor<std::int64_t, 2>();
    auto mka = mk.accessor<bool, 2>();

    struct Group {
        std::int64_t row;
        std::vector<std::int64_t> members;
    };
    std::vector<Group> groups;
    std::vector<std::int64_t> pair_row, pair_i, pair_j;
    for (std::int64_t b = 0; b < B; ++b) {
        std::vector<std::vector<std::int64_t>> by_class;
        for (std::int64_t i = 0; i < P; ++i) {
            if (!mka[b][i] || eqa[b][i] < 0) continue;
            const auto k = static_cast<std::size_t>(eqa[b][i]);
            if (by_class.size() <= k) by_class.resize(k + 1);
            by_class[k].push_back(i);
        }
        for (auto& members : by_class) {
            if (members.size() < 2) continue;
            for (std::int64_t i : members)
                for (std::int64_t j : members) {
                    pair_row.push_back(b);
                    pair_i.push_back(i);
                    pair_j.push_back(j);
                }
            groups.push_back({b, std::move(members)});
        }
    }
    if (groups.empty()) return perm.to(pred.device());

    const auto dev = pred.device();
    const auto opts = torch::TensorOptions().dtype(torch::kInt64);
    const torch::Tensor r = torch::tensor(pair_row, opts).to(dev);
    const torch::Tensor pi = torch::tensor(pair_i, opts).to(dev);
    const torch::Tensor pj = torch::tensor(pair_j, opts).to(dev);
    const std::int64_t k = std::min<std::int64_t>(match_points, points.size(2));
    const torch::Tensor pts = points.narrow(2, 0, k);
    using torch::indexing::Slice;
    const torch::Tensor a = transform_points(pred.index({r, pi}), pts.index({r, pi}));
    const torch::Tensor c = transform_points(gt.index({r, pj}), pts.index({r, pj}));
    const torch::Tensor cost = chamfer_distance(a, c).to(torch::kCPU).to(torch::kFloat64).contiguous();
    const double* cp = cost.data_ptr<double>();

    auto pa = perm.accessor<std::int64_t, 2>();
    std::size_t offset = 0;
    for (const Group& g : groups) {
        const int n = static_cast<int>(g.members.size());
        std::vector<double> m(cp + offset, cp + offset + static_cast<std::size_t>(n) * n);
        offset += static_cast<std::size_t>(n) * n;
        const std::vector<int> assign = solve_assignment(m, n);
        for (int i = 0; i < n; ++i) pa[g.row][g.members[i]] = g.members[assign[i]];
    }
    return perm.to(dev);
}

torch::Tensor gather_slots(const torch::Tensor& gt, const torch::Tensor& perm) {
    return gt.gather(1, perm.unsqueeze(-1).expand({-1, -1, gt.size(-1)}));
}

torch::Tensor scatter_slots(const torch::Tensor& pred, const torch::Tensor& perm) {
    return torch::zeros_like(pred).scatter(1, perm.unsqueeze(-1).expand({-1, -1, pred.size(-1)}), pred);
}

}  // namespace partasm::model
