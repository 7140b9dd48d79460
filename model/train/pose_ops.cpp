// Rigid transforms of point tensors by [t, q] pose rows (model/train/pose_ops.h).
#include "model/train/pose_ops.h"

namespace partasm::model {
namespace {

torch::Tensor cross3(const torch::Tensor& a, const torch::Tensor& b) {
    const torch::Tensor a0 = a.select(-1, 0), a1 = a.select(-1, 1), a2 = a.select(-1, 2);
    const torch::Tensor b0 = b.select(-1, 0), b1 = b.select(-1, 1), b2 = b.select(-1, 2);
    return torch::stack({a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0}, -1);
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

}  // namespace partasm::model
