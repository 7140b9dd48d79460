// MPI ranks for batch jobs (a no-op single rank without MPI).
#include "pipeline/batch/distributed.h"

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <string>

#include "io/error.h"

#if defined(PARTASM_HAVE_MPI)
// The C API only: Open MPI would otherwise pull in its deprecated C++ bindings.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace partasm::pipeline {

namespace {

bool launched_by_mpi() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
        if (std::getenv(v)) return true;
    return false;
}

}  // namespace

bool mpi_available() {
#if defined(PARTASM_HAVE_MPI)
    return true;
#else
    return false;
#endif
}

DistributedScope::DistributedScope() : uncaught_(std::uncaught_exceptions()) {
    if (const char* local = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE"))
        local_size_ = std::max(1, std::atoi(local));
#if defined(PARTASM_HAVE_MPI)
    if (!launched_by_mpi()) return;
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (initialised) throw Error(ErrorKind::usage, "MPI is initialised already");
    if (MPI_Init(nullptr, nullptr) != MPI_SUCCESS) throw Error(ErrorKind::usage, "MPI_Init failed");
    active_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
#else
    if (launched_by_mpi() && std::getenv("OMPI_COMM_WORLD_SIZE") &&
        std::atoi(std::getenv("OMPI_COMM_WORLD_SIZE")) > 1)
        throw Error(ErrorKind::usage,
                    "started by mpirun, but this partasm was built without MPI (PARTASM_WITH_MPI)");
#endif
}

DistributedScope::~DistributedScope() {
#if defined(PARTASM_HAVE_MPI)
    if (!active_) return;
    if (std::uncaught_exceptions() > uncaught_ && size_ > 1) MPI_Abort(MPI_COMM_WORLD, 1);
    MPI_Finalize();
#endif
}

void DistributedScope::barrier() const {
#if defined(PARTASM_HAVE_MPI)
    if (active_ && size_ > 1) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

bool DistributedScope::all(bool value) const {
#if defined(PARTASM_HAVE_MPI)
    if (active_ && size_ > 1) {
        int in = value ? 1 : 0, out = 0;
        MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
        return out != 0;
    }
#endif
    return value;
}

std::string DistributedScope::log_prefix() const {
    if (size_ <= 1) return "";
    return "[rank " + std::to_string(rank_) + "/" + std::to_string(size_) + "] ";
}

}  // namespace partasm::pipeline
