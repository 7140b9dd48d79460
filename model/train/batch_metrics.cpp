// SCD / PA / CA on a batch of final predictions (REFERENCE.md "Metrics"; the validation pass of
// `partasm train` uses them).
#include <fmt/format.h>

#include <algorithm>

#include "io/error.h"
#include "model/train/metrics.h"
#include "model/train/batch.h"
#include "model/train/batch_metrics.h"
#include "model/train/chamfer.h"
#include "model/train/losses.h"
#include "model/train/part_symmetry.h"
#include "model/train/pose_ops.h"

namespace partasm::model {

ShapeMetrics shape_metrics(const torch::Tensor& pred_in, const Batch& batch, double pa_threshold,
                           double ca_threshold, int match_points) {
    torch::NoGradGuard no_grad;
    const std::int64_t B = batch.size(), P = batch.slot_count(), n = batch.points.size(2);
    const torch::Tensor perm = match_assignment(pred_in, batch.poses, batch.points,
                                                batch.equivalence, batch.mask, match_points);
    const torch::Tensor pred = scatter_slots(pred_in, perm);  // prediction per ground-truth slot
    ShapeMetrics m;
    const torch::Tensor posed_pred = transform_points(pred, batch.points);  // B x P x n x 3
    const torch::Tensor posed_gt = transform_points(batch.poses, batch.points);

    // PA: per-part Chamfer between the part under predicted and true pose < tau_p.
    const torch::Tensor part_cd =
        chamfer_distance(posed_pred.reshape({B * P, n, 3}), posed_gt.reshape({B * P, n, 3}))
            .reshape({B, P});
    m.parts = batch.mask.sum(1);
    m.parts_correct = ((part_cd < pa_threshold) & batch.mask).sum(1);
    m.part_cd = part_cd.masked_fill(batch.mask.logical_not(), 0.0);

    // SCD over the real parts' points (not the reference's 20 padded slots).
    const torch::Tensor valid = batch.mask.unsqueeze(-1).expand({B, P, n}).reshape({B, P * n});
    m.scd = chamfer_distance(posed_pred.reshape({B, P * n, 3}), posed_gt.reshape({B, P * n, 3}),
                             valid, valid);

    // CA: every ordered contact pair (i, j): c_ij posed by part i, c_ji posed by part j.
    const torch::Tensor flag = batch.contacts.select(-1, 0) > 0.5;            // B x P x P
    const torch::Tensor cij = batch.contacts.narrow(-1, 1, 3).unsqueeze(-2);  // B x P x P x 1 x 3
    const torch::Tensor cji = batch.contacts.transpose(1, 2).narrow(-1, 1, 3).unsqueeze(-2);
    const torch::Tensor pi = pred.unsqueeze(2).expand({B, P, P, 7});
    const torch::Tensor pj = pred.unsqueeze(1).expand({B, P, P, 7});
    const torch::Tensor d =
        (transform_points(pi, cij) - transform_points(pj, cji)).square().sum(-1).squeeze(-1);
    const torch::Tensor pair_mask = flag & batch.mask.unsqueeze(2) & batch.mask.unsqueeze(1);
    m.contacts = pair_mask.sum({1, 2});
    m.contacts_correct = ((d < ca_threshold) & pair_mask).sum({1, 2});

    // Symmetry-aware CA: (i, j) is correct when some g c_ij posed by part i and h c_ji posed by
    // part j are within tau_c, g and h symmetries of parts i and j (identity included, so never
    // below CA). Only the pairs in contact are evaluated.
    const torch::Tensor sym = part_symmetries(batch.points, batch.mask, pa_threshold);  // B P 24
    const torch::Tensor pairs = pair_mask.nonzero();  // C x 3: b, i, j
    m.contacts_correct_sym = torch::zeros({B}, torch::kInt64);
    if (pairs.size(0) > 0) {
        const torch::Tensor b = pairs.select(1, 0), i = pairs.select(1, 1), j = pairs.select(1, 2);
        const torch::Tensor rot = axis_rotations().to(pred.device());  // 24 x 3 x 3
        const auto images = [&](const torch::Tensor& c) {  // C x 3 -> C x 24 x 3: g c for every g
            return torch::einsum("gab,cb->cga", {rot, c});
        };
        const torch::Tensor ci = images(batch.contacts.index({b, i, j}).narrow(-1, 1, 3));
        const torch::Tensor cj = images(batch.contacts.index({b, j, i}).narrow(-1, 1, 3));
        const torch::Tensor wi = transform_points(pred.index({b, i}), ci);  // C x 24 x 3
        const torch::Tensor wj = transform_points(pred.index({b, j}), cj);
        const torch::Tensor dd = (wi.unsqueeze(2) - wj.unsqueeze(1)).square().sum(-1);  // C 24 24
        const torch::Tensor allowed =
            sym.index({b, i}).unsqueeze(2) & sym.index({b, j}).unsqueeze(1);
        const torch::Tensor best =
            dd.masked_fill(allowed.logical_not(), std::numeric_limits<float>::infinity())
                .flatten(1)
                .amin(1);
        m.contacts_correct_sym.index_add_(0, b.to(torch::kCPU),
                                          (best < ca_threshold).to(torch::kCPU, torch::kInt64));
    }
    m.contacts_correct_sym = m.contacts_correct_sym.to(pred.device());
    return m;
}

torch::Tensor poses_tensor(const std::vector<io::PoseMatrix>& poses, std::int64_t P) {
    torch::Tensor t = identity_poses({static_cast<std::int64_t>(poses.size()), P}, torch::kFloat32);
    auto a = t.accessor<float, 3>();
    for (std::size_t b = 0; b < poses.size(); ++b)
        for (Eigen::Index i = 0; i < poses[b].rows() && i < P; ++i)
            for (int k = 0; k < 7; ++k) a[b][i][k] = poses[b](i, k);
    return t;
}

io::PoseMatrix pose_matrix(const torch::Tensor& poses, std::int64_t b, std::int64_t parts) {
    const torch::Tensor row =
        poses.select(0, b).narrow(0, 0, parts).to(torch::kCPU, torch::kFloat32).contiguous();
    io::PoseMatrix m(parts, 7);
    std::copy(row.data_ptr<float>(), row.data_ptr<float>() + parts * 7, m.data());
    return m;
}

std::vector<ShapeScore> score_shapes(const std::vector<const io::ShapeRecord*>& truth,
                                     const std::vector<io::PoseMatrix>& predicted,
                                     const MetricOptions& o) {
    if (truth.size() != predicted.size())
        throw Error(ErrorKind::usage, fmt::format("score_shapes: {} shapes but {} predictions",
                                                  truth.size(), predicted.size()));
    std::vector<ShapeScore> out(truth.size());
    constexpr std::size_t kChunk = 16;
    for (std::size_t c0 = 0; c0 < truth.size(); c0 += kChunk) {
        const std::size_t c1 = std::min(truth.size(), c0 + kChunk);
        std::vector<const io::ShapeRecord*> recs(truth.begin() + c0, truth.begin() + c1);
        std::vector<io::PoseMatrix> preds(predicted.begin() + c0, predicted.begin() + c1);
        int n = std::numeric_limits<int>::max();
        std::size_t max_parts = 1;
        for (std::size_t i = 0; i < recs.size(); ++i) {
            if (static_cast<std::size_t>(preds[i].rows()) != recs[i]->part_count())
                throw Error(ErrorKind::usage,
                            fmt::format("{}: {} parts but {} predicted poses", recs[i]->shape_id,
                                        recs[i]->part_count(), preds[i].rows()));
            n = std::min(n, static_cast<int>(recs[i]->points_per_part()));
            max_parts = std::max(max_parts, recs[i]->part_count());
        }
        if (o.points > 0) n = std::min(n, o.points);
        const Batch batch = make_batch(recs, n, static_cast<int>(max_parts));
        const ShapeMetrics m = shape_metrics(poses_tensor(preds, batch.slot_count()), batch,
                                             o.pa_threshold, o.ca_threshold, o.match_points);
        for (std::size_t i = 0; i < recs.size(); ++i) {
            ShapeScore& s = out[c0 + i];
            const auto b = static_cast<std::int64_t>(i);
            s.scd = m.scd[b].item<double>();
            s.parts_correct = static_cast<int>(m.parts_correct[b].item<std::int64_t>());
            s.parts = static_cast<int>(m.parts[b].item<std::int64_t>());
            s.contacts_correct = static_cast<int>(m.contacts_correct[b].item<std::int64_t>());
            s.contacts_correct_sym =
                static_cast<int>(m.contacts_correct_sym[b].item<std::int64_t>());
            s.contacts = static_cast<int>(m.contacts[b].item<std::int64_t>());
            const torch::Tensor cd = m.part_cd[b].to(torch::kCPU, torch::kFloat32).contiguous();
            s.part_chamfer.assign(cd.data_ptr<float>(),
                                  cd.data_ptr<float>() + recs[i]->part_count());
        }
    }
    return out;
}

ShapeScore inprocess_score(const io::ShapeRecord& r, const std::vector<ShapeScore>& copies) {
    const std::size_t p = r.part_count();
    if (copies.size() != p)
        throw Error(ErrorKind::usage, fmt::format("inprocess_score: {}: {} copies for {} parts",
                                                  r.shape_id, copies.size(), p));
    ShapeScore agg;
    double scd = 0;
    for (std::size_t i = 0; i < p; ++i) {
        int pairs_without_i = 0, pairs_with_i = 0;
        for (std::size_t a = 0; a < p; ++a)
            for (std::size_t b = 0; b < p; ++b)
                if (a != b && r.contacts(r.contact_row(a, b), 0) > 0.5f)
                    ++((a == i || b == i) ? pairs_with_i : pairs_without_i);
        const ShapeScore& c = copies[i];
        agg.parts_correct += std::max(0, c.parts_correct - int(p - 1));
        agg.contacts_correct += std::max(0, c.contacts_correct - pairs_without_i);
        agg.contacts_correct_sym += std::max(0, c.contacts_correct_sym - pairs_without_i);
        agg.contacts += pairs_with_i;
        scd += c.scd;
    }
    agg.parts = int(p);
    agg.scd = p ? scd / double(p) : 0.0;
    return agg;
}

void MetricTotals::add(const ShapeScore& s) {
    ++shapes;
    parts += s.parts;
    parts_correct += s.parts_correct;
    contacts += s.contacts;
    contacts_correct += s.contacts_correct;
    contacts_correct_sym += s.contacts_correct_sym;
    scd_sum += s.scd;
    shape_pa_sum += s.part_accuracy();
}

void MetricTotals::merge(const MetricTotals& o) {
    shapes += o.shapes;
    parts += o.parts;
    parts_correct += o.parts_correct;
    contacts += o.contacts;
    contacts_correct += o.contacts_correct;
    contacts_correct_sym += o.contacts_correct_sym;
    scd_sum += o.scd_sum;
    shape_pa_sum += o.shape_pa_sum;
}

nlohmann::json MetricTotals::to_json() const {
    return {{"shapes", shapes},  {"scd", mean_scd()},
            {"pa", pooled_pa()}, {"pa_per_shape", per_shape_pa()},
            {"ca", ca()},        {"ca_sym", ca_sym()},
            {"parts", parts},    {"contacts", contacts}};
}

}  // namespace partasm::model
