// The training losses (paper III-C): translation, rotation and shape Chamfer terms, matching
// inside equivalence classes, and the Min-of-N objective over noise samples.
// Tensor conventions (REFERENCE.md):
//   B shapes, P part slots (padded; P <= max_parts), n points per part, S noise samples.
//   pose rows [tx, ty, tz, qw, qx, qy, qz]: canonical part frame -> normalized object space,
//   x = R(q) c + t.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "model/train/batch.h"

namespace partasm::model {

struct LossWeights {
    double translation = 1.0;  ///< lambda_t
    double rotation = 10.0;    ///< lambda_r
    double shape = 1.0;        ///< lambda_s
};

/// Per-shape loss terms (each a B-vector).
struct LossTerms {
    torch::Tensor translation;  ///< mean over real parts of |t - t*|^2
    torch::Tensor rotation;     ///< mean over real parts of Chamfer(R p, R* p)
    torch::Tensor shape;        ///< Chamfer between the assembled shapes over real parts
    torch::Tensor total(const LossWeights& w) const {
        return w.translation * translation + w.rotation * rotation + w.shape * shape;
    }
};

/// Loss terms of predicted poses against ground truth (B x P x 7 each), points B x P x n x 3,
/// mask B x P. Points of padded slots never contribute. The shape Chamfer uses the first
/// `shape_points` points of every part (0 = all n): it costs O((P n)^2) per shape, the part-wise
/// terms only O(P n^2).
LossTerms pose_losses(const torch::Tensor& pred, const torch::Tensor& gt,
                      const torch::Tensor& points, const torch::Tensor& mask,
                      std::int64_t shape_points = 0);

/// Matching of predictions to ground-truth slots inside each equivalence class of >= 2 real
/// parts (REFERENCE.md "Training"): Hungarian assignment on the Chamfer distance between part i
/// posed by the prediction and part j posed by the truth, using the first `match_points` points
/// of each part. No gradient. Returns perm (B x P int64): part i is matched to slot perm[i]
/// (identity outside classes and in padded slots).
torch::Tensor match_assignment(const torch::Tensor& pred, const torch::Tensor& gt,
                               const torch::Tensor& points, const torch::Tensor& equivalence,
                               const torch::Tensor& mask, int match_points = 100);
/// gt reordered by perm: row i becomes gt[perm[i]] (the truth each prediction is compared with).
torch::Tensor gather_slots(const torch::Tensor& gt, const torch::Tensor& perm);
/// pred moved to the slots it was matched to: row perm[i] becomes pred[i].
torch::Tensor scatter_slots(const torch::Tensor& pred, const torch::Tensor& perm);

/// The training objective: every layer supervised after matching, summed over layers, Min-of-N
/// over the S samples (rows sample-major, S * B), mean over the B shapes.
struct ObjectiveResult {
    torch::Tensor loss;         ///< scalar
    torch::Tensor per_shape;    ///< B, the minimum over samples
    torch::Tensor best_sample;  ///< B int64
};
struct ObjectiveOptions {
    LossWeights weights;
    int match_points = 100;         ///< points per part in the matching cost
    std::int64_t shape_points = 0;  ///< points per part in the shape Chamfer (0 = all)
};
/// `repeated` is the batch repeated `samples` times (Batch::repeat); its mask may differ from the
/// network's input mask (PartDrop: dropped parts are neither seen nor supervised).
ObjectiveResult min_of_n_objective(const std::vector<torch::Tensor>& layer_poses,
                                   const Batch& repeated, std::int64_t samples,
                                   const ObjectiveOptions& options);

}  // namespace partasm::model
