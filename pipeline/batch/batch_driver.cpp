// The batch driver: sharded parallel runs with progress, failure records and resume.
#include "pipeline/batch/batch_driver.h"

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

#include "io/log.h"
#include "io/text.h"

namespace partasm::pipeline {

ShardSelection parse_shard_selection(const std::string& text) {
    const auto slash = text.find('/');
    const auto bad = [&] {
        return Error(ErrorKind::usage, "--shard '" + text + "': expected i/n with 0 <= i < n");
    };
    if (slash == std::string::npos || slash == 0 || slash + 1 >= text.size()) throw bad();
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    if (a.find_first_not_of("0123456789") != std::string::npos ||
        b.find_first_not_of("0123456789") != std::string::npos || a.size() > 9 || b.size() > 9)
        throw bad();
    ShardSelection s{std::stoul(a), std::stoul(b)};
    if (s.count == 0 || s.index >= s.count) throw bad();
    return s;
}

ShardSelection combine_selection(const ShardSelection& job, int rank, int ranks) {
    const auto r = static_cast<std::size_t>(std::max(rank, 0));
    const auto k = static_cast<std::size_t>(std::max(ranks, 1));
    return ShardSelection{r * job.count + job.index, job.count * k};
}

std::size_t shard_count(std::size_t items, std::size_t shard_size) {
    return shard_size == 0 ? 0 : (items + shard_size - 1) / shard_size;
}

namespace {

using Clock = std::chrono::steady_clock;

// One shard being run: its item range, how many of its items are still to finish, and the
// failures recorded so far.
struct ShardState {
    std::size_t index = 0, first = 0, end = 0;
    std::atomic<std::size_t> remaining{0};
    std::mutex mutex;
    std::vector<ItemFailure> failures;
};

// Runs one item; every exception becomes the item's failure record (its file name left empty).
std::optional<ItemFailure> process_item(const ShardedJob& job, std::size_t item) {
    try {
        job.process(item);
        return std::nullopt;
    } catch (const StageError& e) {
        return ItemFailure{item, "", e.stage(), e.kind(), io::sanitize_name(e.what())};
    } catch (const Error& e) {
        return ItemFailure{item, "", "process", e.kind(), io::sanitize_name(e.what())};
    } catch (const std::bad_alloc&) {
        return ItemFailure{item, "", "process", ErrorKind::geometry, "out of memory"};
    } catch (const std::exception& e) {
        return ItemFailure{item, "", "process", ErrorKind::geometry, io::sanitize_name(e.what())};
    }
}

}  // namespace

BatchSummary run_sharded_batch(const ShardedJob& job, const BatchOptions& options) {
    if (options.shard_size == 0) throw Error(ErrorKind::usage, "shard size must be at least 1");
    if (options.selection.count == 0 || options.selection.index >= options.selection.count)
        throw Error(ErrorKind::usage, "invalid shard selection");
    const auto start = Clock::now();
    BatchSummary summary;
    summary.items = job.item_count;
    summary.shards = shard_count(job.item_count, options.shard_size);

    // The shards to run now, and their items in index order.
    std::vector<std::unique_ptr<ShardState>> shards;
    std::vector<std::size_t> shard_of_slot;  // per item to run: index into `shards`
    std::vector<std::size_t> items;
    for (std::size_t k = 0; k < summary.shards; ++k) {
        if (!options.selection.selects(k)) continue;
        const std::size_t first = k * options.shard_size;
        const std::size_t end = std::min(first + options.shard_size, job.item_count);
        summary.selected_items += end - first;
        if (options.resume && job.shard_done && job.shard_done(k)) {
            ++summary.shards_skipped;
            continue;
        }
        auto s = std::make_unique<ShardState>();
        s->index = k;
        s->first = first;
        s->end = end;
        s->remaining = end - first;
        for (std::size_t i = first; i < end; ++i) {
            items.push_back(i);
            shard_of_slot.push_back(shards.size());
        }
        shards.push_back(std::move(s));
    }
    if (summary.shards_skipped > 0)
        spdlog::info("{}resume: {} of the selected shards are finished already", options.prefix,
                     summary.shards_skipped);

    std::atomic<std::size_t> next{0}, done{0}, failed{0}, written{0};
    std::mutex fatal_mutex, first_failure_mutex;
    std::exception_ptr fatal;
    std::atomic<bool> stop{false};

    const auto finish = [&](ShardState& s) {
        std::vector<ItemFailure> failures;
        {
            std::lock_guard<std::mutex> lock(s.mutex);
            failures = std::move(s.failures);
        }
        std::sort(failures.begin(), failures.end(),
                  [](const ItemFailure& a, const ItemFailure& b) { return a.item < b.item; });
        if (!failures.empty()) {
            std::lock_guard<std::mutex> lock(first_failure_mutex);
            if (!summary.first_failure || failures.front().item < summary.first_failure->item)
                summary.first_failure = failures.front();
        }
        try {
            job.finish_shard(s.index, s.first, s.end, failures);
            ++written;
        } catch (...) {
            std::lock_guard<std::mutex> lock(fatal_mutex);
            if (!fatal) fatal = std::current_exception();
            stop = true;
        }
    };

    const auto run_item = [&](std::size_t slot) {
        const std::size_t item = items[slot];
        ShardState& s = *shards[shard_of_slot[slot]];
        std::optional<ItemFailure> failure = process_item(job, item);
        if (failure) {
            failure->file =
                io::sanitize_name(job.item_file ? job.item_file(item) : std::to_string(item));
            spdlog::debug("{}{}: {} failed: {}", options.prefix, failure->file, failure->stage,
                          failure->reason);
            ++failed;
            std::lock_guard<std::mutex> lock(s.mutex);
            s.failures.push_back(std::move(*failure));
        }
        ++done;
        if (--s.remaining == 0) finish(s);
    };

    {
        ProgressDisplay progress(
            items.size(),
            {options.progress, options.progress_interval_s, options.unit, options.prefix}, done,
            &failed);
        const int threads =
            options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
        tbb::task_arena arena(threads);
        // One pulling loop per thread keeps dispatch in index order; nested TBB parallelism of
        // the item function (e.g. over parts) runs inside the same arena.
        arena.execute([&] {
            tbb::parallel_for(0, threads, 1, [&](int) {
                for (;;) {
                    if (stop) return;
                    const std::size_t slot = next++;
                    if (slot >= items.size()) return;
                    run_item(slot);
                }
            });
        });
        progress.stop();
    }
    if (fatal) std::rethrow_exception(fatal);

    summary.processed = done.load();
    summary.failed = failed.load();
    summary.succeeded = summary.processed - summary.failed;
    summary.shards_written = written.load();
    summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return summary;
}

}  // namespace partasm::pipeline
