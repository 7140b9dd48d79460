// Rigid transforms of point tensors by pose rows [tx, ty, tz, qw, qx, qy, qz] (REFERENCE.md).
#pragma once

#include <torch/torch.h>

namespace partasm::model {

/// Rotates points (... x n x 3) by unit quaternions (... x 4, [w, x, y, z]).
torch::Tensor quaternion_rotate(const torch::Tensor& q, const torch::Tensor& points);
/// Applies poses (... x 7) to points (... x n x 3): R(q) p + t.
torch::Tensor transform_points(const torch::Tensor& poses, const torch::Tensor& points);
/// The identity pose [0,0,0,1,0,0,0] broadcast to sizes... x 7.
torch::Tensor identity_poses(torch::IntArrayRef leading, const torch::TensorOptions& options);

}  // namespace partasm::model
