// SCD, PA and CA (REFERENCE.md "Metrics") of a batch of predictions, in tensors, and the
// conversions between pose tensors and io::PoseMatrix.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "io/shape_record.h"
#include "model/train/batch.h"

namespace partasm::model {

/// Per-shape evaluation of final poses (after matching): SCD over real parts, parts within the
/// PA threshold, contact pairs within the CA threshold.
struct ShapeMetrics {
    torch::Tensor scd;               ///< B float
    torch::Tensor parts_correct;     ///< B int64
    torch::Tensor parts;             ///< B int64
    torch::Tensor contacts_correct;  ///< B int64
    /// B int64: contact pairs within the CA threshold when each contact point may be replaced by
    /// its image under a symmetry of its part (part_symmetry.h): a part placed as its own
    /// symmetric twin is not counted wrong.
    torch::Tensor contacts_correct_sym;
    torch::Tensor contacts;  ///< B int64
    /// B x P float: each true part's Chamfer to its matched prediction (the PA test's value; 0 in
    /// padding slots).
    torch::Tensor part_cd;
};
ShapeMetrics shape_metrics(const torch::Tensor& pred, const Batch& batch,
                           double pa_threshold = 0.01, double ca_threshold = 0.01,
                           int match_points = 100);
/// B x P x 7 float tensor of per-shape pose matrices (padded with identity up to P rows).
torch::Tensor poses_tensor(const std::vector<io::PoseMatrix>& poses, std::int64_t P);
/// Row b of a B x P x 7 tensor as a parts x 7 PoseMatrix.
io::PoseMatrix pose_matrix(const torch::Tensor& poses, std::int64_t b, std::int64_t parts);

}  // namespace partasm::model
