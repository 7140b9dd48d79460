// The batch driver: runs one function over many items in parallel (TBB), grouped into shards
// that are finished (written) as soon as all their items are done, with per-item failure
// records instead of aborting, a progress display, `--shard i/n` job-array selection, resume
// (finished shards are skipped) and MPI ranks (pipeline/batch/distributed.h) splitting the shards.
//
// Items are numbered 0..N-1 in a fixed order; shard k holds items [k*S, min((k+1)*S, N)) for
// shard size S, so the shard contents never depend on how many processes or threads run them.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/error.h"
#include "pipeline/batch/progress.h"
#include "pipeline/duration.h"
#include "pipeline/stage_error.h"

namespace partasm::pipeline {

/// `--shard i/n`: this process does the shards k with k % count == index.
struct ShardSelection {
    std::size_t index = 0;
    std::size_t count = 1;

    bool selects(std::size_t shard) const { return shard % count == index; }
};

/// Parses "i/n" (0 <= i < n); throws Error(usage) otherwise.
ShardSelection parse_shard_selection(const std::string& text);

/// The selection of MPI rank `rank` of `ranks` within a job-array selection: worker
/// rank*count + index of count*ranks, so every shard it gets is also one of the job's.
ShardSelection combine_selection(const ShardSelection& job, int rank, int ranks);

/// Why one item was skipped.
struct ItemFailure {
    std::size_t item = 0;  ///< item index
    std::string file;      ///< the input it came from
    std::string stage;     ///< "import", "sampling", ... ("process" when unknown)
    ErrorKind kind = ErrorKind::geometry;
    std::string reason;  ///< the error message
};

struct BatchOptions {
    /// Items per shard (>= 1). Default 64.
    std::size_t shard_size = 64;
    /// Which shards this process runs (already combined with the MPI rank).
    ShardSelection selection;
    /// Skip shards for which `ShardedJob::shard_done` says true.
    bool resume = false;
    /// Worker threads; 0 = all cores.
    int threads = 0;
    ProgressMode progress = ProgressMode::automatic;
    /// Seconds between plain progress lines (ProgressMode::lines). Default 10.
    double progress_interval_s = 10.0;
    /// What the items are called in the progress display ("shapes").
    std::string unit = "items";
    /// Put in front of progress lines ("[rank 1/4] "), may be empty.
    std::string prefix;
};

/// What one process did.
struct BatchSummary {
    std::size_t items = 0;           ///< all items (every shard)
    std::size_t selected_items = 0;  ///< items of the shards this process was given
    std::size_t processed = 0;       ///< items run now
    std::size_t succeeded = 0;       ///< of those, without failure
    std::size_t failed = 0;
    std::size_t shards = 0;          ///< all shards
    std::size_t shards_written = 0;  ///< finished now
    std::size_t shards_skipped = 0;  ///< already finished (resume)
    /// The failure of the lowest item index among the items run now (its file, stage, kind and
    /// reason: what a batch's one error line names), if any failed.
    std::optional<ItemFailure> first_failure;
    double seconds = 0.0;
    double items_per_second() const { return seconds > 0 ? processed / seconds : 0.0; }
};

/// Callbacks of a sharded batch. `process` and `finish_shard` are called concurrently from
/// worker threads (for different items / shards) and must be thread-safe.
struct ShardedJob {
    std::size_t item_count = 0;
    /// The input an item comes from (for failure records).
    std::function<std::string(std::size_t item)> item_file;
    /// Processes one item; throws Error (StageError to name the stage) to record a failure.
    std::function<void(std::size_t item)> process;
    /// Called once per shard after all its items ran, with the shard's failures in item order;
    /// an Error thrown here is fatal for the batch (rethrown by run_sharded_batch).
    std::function<void(std::size_t shard, std::size_t first_item, std::size_t end_item,
                       const std::vector<ItemFailure>& failures)>
        finish_shard;
    /// With BatchOptions::resume: whether a shard is complete already (then it is skipped).
    std::function<bool(std::size_t shard)> shard_done;
};

/// Number of shards for n items.
std::size_t shard_count(std::size_t items, std::size_t shard_size);

/// Runs the job. Items are dispatched in index order (so that at most about `threads` shards are
/// in flight and their results can be freed as each shard finishes). Throws Error(usage) for a
/// zero shard size, and rethrows the first Error of `finish_shard` after the running items end.
BatchSummary run_sharded_batch(const ShardedJob& job, const BatchOptions& options);

/// Typed convenience: `process` returns an R per item; `write` gets each shard's successful
/// results (item index, R) in item order plus its failures.
template <class R>
BatchSummary run_sharded_batch(
    std::size_t item_count, std::function<std::string(std::size_t)> item_file,
    std::function<R(std::size_t)> process,
    std::function<void(std::size_t shard, std::vector<std::pair<std::size_t, R>>& results,
                       const std::vector<ItemFailure>& failures)>
        write,
    std::function<bool(std::size_t)> shard_done, const BatchOptions& options) {
    std::vector<std::optional<R>> slots(item_count);
    ShardedJob job;
    job.item_count = item_count;
    job.item_file = std::move(item_file);
    job.process = [&](std::size_t i) { slots[i] = process(i); };
    job.finish_shard = [&](std::size_t shard, std::size_t first, std::size_t end,
                           const std::vector<ItemFailure>& failures) {
        std::vector<std::pair<std::size_t, R>> results;
        for (std::size_t i = first; i < end; ++i)
            if (slots[i]) results.emplace_back(i, std::move(*slots[i]));
        for (std::size_t i = first; i < end; ++i) slots[i].reset();
        write(shard, results, failures);
    };
    job.shard_done = std::move(shard_done);
    return run_sharded_batch(job, options);
}

}  // namespace partasm::pipeline
