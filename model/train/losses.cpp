// Losses, paper III-C, with the conventions of REFERENCE.md (squared distances, means over points
// and over real parts as in DGL-Net's code).
#include "model/train/losses.h"

#include <limits>
#include <vector>

#include "model/engine/matching.h"
#include "model/train/chamfer.h"
#include "model/train/pose_ops.h"

namespace partasm::model {

LossTerms pose_losses(const torch::Tensor& pred, const torch::Tensor& gt,
                      const torch::Tensor& points, const torch::Tensor& mask,
                      std::int64_t shape_points) {
    const std::int64_t B = pred.size(0), P = pred.size(1), n = points.size(2);
    LossTerms t;
    // Translation: |t - t*|^2 per part (paper eq. 3), averaged over real parts.
    const torch::Tensor dt = (pred.narrow(-1, 0, 3) - gt.narrow(-1, 0, 3)).square().sum(-1);
    t.translation = masked_mean(dt, mask);

    // Rotation: Chamfer between the part's points under predicted and true rotation (eq. 4);
    // evaluated on the real parts only, then scattered back.
    const torch::Tensor rows = mask.reshape({-1}).nonzero().squeeze(1);
    const torch::Tensor flat_pts = points.reshape({B * P, n, 3}).index_select(0, rows);
    const torch::Tensor rp = quaternion_rotate(
        pred.reshape({B * P, 7}).index_select(0, rows).narrow(-1, 3, 4), flat_pts);
    const torch::Tensor rg =
        quaternion_rotate(gt.reshape({B * P, 7}).index_select(0, rows).narrow(-1, 3, 4), flat_pts);
    const torch::Tensor cd = chamfer_distance(rp, rg);
    const torch::Tensor per_part =
        torch::zeros({B * P}, cd.options()).index_add(0, rows, cd).reshape({B, P});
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
        const torch::Tensor perm = match_assignment(pred, rep.poses, rep.points, rep.equivalence,
                                                    rep.mask, o.match_points);
        const torch::Tensor term =
            pose_losses(pred, gather_slots(rep.poses, perm), rep.points, rep.mask, o.shape_points)
                .total(o.weights);
        total = total.defined() ? total + term : term;
    }
    const std::int64_t B = rep.size() / samples;
    // Min-of-N (paper eq. 2): the minimum over noise samples of the loss summed over layers.
    auto [best, index] = total.reshape({samples, B}).min(0);
    return {best.mean(), best, index};
}

// ---- tensors: matching predictions to ground-truth slots ---------------------------------------

torch::Tensor match_assignment(const torch::Tensor& pred, const torch::Tensor& gt,
                               const torch::Tensor& points, const torch::Tensor& equivalence,
                               const torch::Tensor& mask, int match_points) {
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
    const torch::Tensor cost =
        chamfer_distance(a, c).to(torch::kCPU).to(torch::kFloat64).contiguous();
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
    return torch::zeros_like(pred).scatter(1, perm.unsqueeze(-1).expand({-1, -1, pred.size(-1)}),
                                           pred);
}

}  // namespace partasm::model
