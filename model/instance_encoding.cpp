// Instance encoding, paper III-A and Algorithm 1.
#include "model/nn.h"

namespace partasm::model {

torch::Tensor instance_encoding(const torch::Tensor& slots, const torch::Tensor& equivalence,
                                const torch::Tensor& mask, EncodingMode mode, int max_parts) {
    const auto options = torch::TensorOptions().dtype(torch::kFloat32).device(slots.device());
    std::vector<torch::Tensor> parts;
    // Algorithm 1: v_inter = one_hot(i) over the N_max slots, v_intra = one_hot(k) of the part's
    // equivalence class C_k; v = (v_inter, v_intra).
    if (mode == EncodingMode::inter || mode == EncodingMode::both)
        parts.push_back(torch::one_hot(slots.clamp(0, max_parts - 1), max_parts).to(options));
    if (mode == EncodingMode::intra || mode == EncodingMode::both)
        parts.push_back(torch::one_hot(equivalence.clamp(0, max_parts - 1), max_parts).to(options));
    if (parts.empty()) return torch::zeros({slots.size(0), slots.size(1), 0}, options);
    torch::Tensor v = parts.size() == 1 ? parts[0] : torch::cat(parts, -1);
    return v * mask.unsqueeze(-1).to(options);
}

}  // namespace partasm::model
