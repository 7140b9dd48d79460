// SCD / PA / CA on a batch of final predictions (REFERENCE.md "Metrics"; the validation pass of
// `partasm train` uses them).
#include "model/nn.h"

namespace partasm::model {

ShapeMetrics shape_metrics(const torch::Tensor& pred_in, const Batch& batch, double pa_threshold,
                           double ca_threshold) {
    torch::NoGradGuard no_grad;
    const std::int64_t B = batch.size(), P = batch.slot_count(), n = batch.points.size(2);
    const torch::Tensor perm = match_assignment(pred_in, batch.poses, batch.points, batch.equivalence, batch.mask);
    const torch::Tensor pred = scatter_slots(pred_in, perm);  // prediction per ground-truth slot
    ShapeMetrics m;
    const torch::Tensor posed_pred = transform_points(pred, batch.points);  // B x P x n x 3
    const torch::Tensor posed_gt = transform_points(batch.poses, batch.points);

    // PA: per-part Chamfer between the part under predicted and true pose < tau_p.
    const torch::Tensor part_cd = chamfer_distance(posed_pred.reshape({B * P, n, 3}), posed_gt.reshape({B * P, n, 3}))
                                      .reshape({B, P});
    m.parts = batch.mask.sum(1);
    m.parts_correct = ((part_cd < pa_threshold) & batch.mask).sum(1);

    // SCD over the real parts' points (not the reference's 20 padded slots).
    const torch::Tensor valid = batch.mask.unsqueeze(-1).expand({B, P, n}).reshape({B, P * n});
    m.scd = chamfer_distance(posed_pred.reshape({B, P * n, 3}), posed_gt.reshape({B, P * n, 3}), valid, valid);

    // CA: every ordered contact pair (i, j): c_ij posed by part i, c_ji posed by part j.
    const torch::Tensor flag = batch.contacts.select(-1, 0) > 0.5;  // B x P x P
    const torch::Tensor cij = batch.contacts.narrow(-1, 1, 3).unsqueeze(-2);                // B x P x P x 1 x 3
    const torch::Tensor cji = batch.contacts.transpose(1, 2).narrow(-1, 1, 3).unsqueeze(-2);
    const torch::Tensor pi = pred.unsqueeze(2).expand({B, P, P, 7});
    const torch::Tensor pj = pred.unsqueeze(1).expand({B, P, P, 7});
    const torch::Tensor d = (transform_points(pi, cij) - transform_points(pj, cji)).square().sum(-1).squeeze(-1);
    const torch::Tensor pair_mask = flag & batch.mask.unsqueeze(2) & batch.mask.unsqueeze(1);
    m.contacts = pair_mask.sum({1, 2});
    m.contacts_correct = ((d < ca_threshold) & pair_mask).sum({1, 2});
    return m;
}

}  // namespace partasm::model
