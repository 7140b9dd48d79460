// Distributed data-parallel training over c10d gloo, configured the env:// way (docs/model.md).
#pragma once

#include <torch/torch.h>

#include <memory>
#include <vector>

namespace partasm::model {

/// A process group over c10d's ProcessGroupGloo, configured the env:// way: MASTER_ADDR,
/// MASTER_PORT, WORLD_SIZE, RANK (torchrun, Slurm and Kubernetes set them). With WORLD_SIZE unset
/// or 1 it is a single-process no-op.
class DistributedContext {
public:
    /// Throws Error(usage) for malformed variables, Error(input) when the rendezvous fails.
    static std::unique_ptr<DistributedContext> from_env();
    ~DistributedContext();
    int rank() const { return rank_; }
    int world_size() const { return world_; }
    /// Sums the tensors over all ranks, in place (CPU round trip for CUDA tensors).
    void all_reduce_sum(std::vector<torch::Tensor>& tensors);
    /// Copies rank 0's values into every rank's tensors, in place.
    void broadcast_from_root(std::vector<torch::Tensor>& tensors);
    void barrier();

    struct Impl;

private:
    DistributedContext() = default;
    int rank_ = 0;
    int world_ = 1;
    std::unique_ptr<Impl> impl_;
};

}  // namespace partasm::model
