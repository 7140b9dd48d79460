// Nearest neighbours between point tensors and the squared-distance Chamfer of REFERENCE.md,
// with the gradient through the gathered distances only.
#pragma once

#include <torch/torch.h>

namespace partasm::model {

/// For each point of a (M x n x 3) the index of its nearest valid point of b (M x m x 3), by
/// squared distance, computed without gradient in chunks; b_valid (M x m bool) may be undefined
/// (all valid). M x n int64.
/// On the CPU a direct tiled loop (no distance matrix in memory); elsewhere nearest_indices_gemm.
torch::Tensor nearest_indices(const torch::Tensor& a, const torch::Tensor& b,
                              const torch::Tensor& b_valid);
/// The same through |a|^2 + |b|^2 - 2 a.b blocks (batched GEMM + argmin): any device.
torch::Tensor nearest_indices_gemm(const torch::Tensor& a, const torch::Tensor& b,
                                   const torch::Tensor& b_valid);

/// Squared-distance Chamfer (REFERENCE.md: mean_a min_b |a-b|^2 + mean_b min_a |a-b|^2) per row
/// M, over the valid points only (a_valid M x n, b_valid M x m bool; undefined = all valid).
/// Nearest neighbours come from nearest_indices (no gradient); the gathered squared distances
/// carry the gradient, so backward costs O(n) instead of cdist's O(n m). M float.
torch::Tensor chamfer_distance(const torch::Tensor& a, const torch::Tensor& b,
                               const torch::Tensor& a_valid = {},
                               const torch::Tensor& b_valid = {});

/// Mean over the last dimension of the entries whose `valid` is true (valid undefined: plain
/// mean; rows with nothing valid give 0).
torch::Tensor masked_mean(const torch::Tensor& values, const torch::Tensor& valid);

}  // namespace partasm::model
