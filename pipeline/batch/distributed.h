// MPI for batch jobs (Open MPI, an optional build feature: PARTASM_WITH_MPI, on by default when
// Open MPI is found). `mpirun -np K partasm preprocess ...` runs K ranks that split the shards;
// without mpirun, or in a build without MPI, the process is rank 0 of 1.
#pragma once

#include <string>

namespace partasm::pipeline {

/// Whether this build has MPI support.
bool mpi_available();

/// Initialises MPI for the scope's lifetime when the process was started by an MPI launcher
/// (OMPI_COMM_WORLD_SIZE / PMI_SIZE / PMIX_RANK in the environment); otherwise does nothing.
/// At most one at a time. When destroyed during stack unwinding with more than one rank, it
/// aborts the whole MPI job (MPI_Abort) so that other ranks do not wait forever in a barrier.
class DistributedScope {
public:
    DistributedScope();
    ~DistributedScope();
    DistributedScope(const DistributedScope&) = delete;
    DistributedScope& operator=(const DistributedScope&) = delete;

    int rank() const { return rank_; }
    int size() const { return size_; }
    /// Ranks on this node (OMPI_COMM_WORLD_LOCAL_SIZE), >= 1: to divide the cores between them.
    int local_size() const { return local_size_; }
    bool active() const { return active_; }
    /// Waits for every rank (no-op with one rank).
    void barrier() const;
    /// Logical AND of `value` over all ranks (the value itself with one rank).
    bool all(bool value) const;
    /// "[rank 1/4] " with more than one rank, else "".
    std::string log_prefix() const;

private:
    int rank_ = 0;
    int size_ = 1;
    int local_size_ = 1;
    bool active_ = false;
    int uncaught_ = 0;
};

}  // namespace partasm::pipeline
