#include "pipeline/batch/batch_driver.h"

#include <gtest/gtest.h>

#include <map>
#include <mutex>
#include <set>

#include "io/error.h"

namespace partasm::pipeline {
namespace {

struct Recorded {
    std::mutex mutex;
    std::map<std::size_t, std::vector<std::pair<std::size_t, int>>> results;
    std::map<std::size_t, std::vector<ItemFailure>> failures;
};

BatchSummary run(std::size_t n, const BatchOptions& options, Recorded& rec,
                 const std::set<std::size_t>& done = {}) {
    return run_sharded_batch<int>(
        n, [](std::size_t i) { return "item" + std::to_string(i); },
        [](std::size_t i) -> int {
            if (i % 5 == 4)
                in_stage("sampling", [&] { throw Error(ErrorKind::geometry, "no surface"); });
            if (i == 7) throw Error(ErrorKind::input, "unreadable");
            return static_cast<int>(i * i);
        },
        [&](std::size_t shard, std::vector<std::pair<std::size_t, int>>& results,
            const std::vector<ItemFailure>& failures) {
            std::lock_guard<std::mutex> lock(rec.mutex);
            EXPECT_EQ(rec.results.count(shard), 0u) << "shard " << shard << " finished twice";
            rec.results[shard] = results;
            rec.failures[shard] = failures;
        },
        [&](std::size_t shard) { return done.count(shard) > 0; }, options);
}

TEST(BatchDriver, RecordsFailuresAndFinishesEveryShardInOrder) {
    BatchOptions o;
    o.shard_size = 3;
    o.threads = 2;
    o.progress = ProgressMode::none;
    Recorded rec;
    const BatchSummary s = run(11, o, rec);
    EXPECT_EQ(s.shards, 4u);
    EXPECT_EQ(s.shards_written, 4u);
    EXPECT_EQ(s.processed, 11u);
    EXPECT_EQ(s.failed, 3u);  // items 4, 7, 9
    EXPECT_EQ(s.succeeded, 8u);
    ASSERT_EQ(rec.results.size(), 4u);
    EXPECT_EQ(rec.results[1], (std::vector<std::pair<std::size_t, int>>{{3, 9}, {5, 25}}));
    EXPECT_EQ(rec.results[3], (std::vector<std::pair<std::size_t, int>>{{10, 100}}));
    ASSERT_EQ(rec.failures[1].size(), 1u);
    EXPECT_EQ(rec.failures[1][0].item, 4u);
    EXPECT_EQ(rec.failures[1][0].file, "item4");
    EXPECT_EQ(rec.failures[1][0].stage, "sampling");
    EXPECT_EQ(rec.failures[1][0].kind, ErrorKind::geometry);
    ASSERT_EQ(rec.failures[2].size(), 1u);
    EXPECT_EQ(rec.failures[2][0].stage, "process");
    EXPECT_EQ(rec.failures[2][0].kind, ErrorKind::input);
    ASSERT_EQ(rec.failures[3].size(), 1u);
    EXPECT_EQ(rec.failures[3][0].item, 9u);
}

TEST(BatchDriver, SelectionAndResumeSkipShards) {
    BatchOptions o;
    o.shard_size = 2;
    o.threads = 1;
    o.progress = ProgressMode::none;
    o.selection = parse_shard_selection("1/2");
    Recorded rec;
    BatchSummary s = run(10, o, rec);
    EXPECT_EQ(s.shards_written, 2u);  // shards 1 and 3 of 0..4
    EXPECT_EQ(rec.results.count(1) + rec.results.count(3), 2u);
    EXPECT_EQ(rec.results.count(0) + rec.results.count(2) + rec.results.count(4), 0u);

    Recorded rec2;
    o.selection = {};
    o.resume = true;
    s = run(10, o, rec2, {0, 3});
    EXPECT_EQ(s.shards_skipped, 2u);
    EXPECT_EQ(s.shards_written, 3u);
    EXPECT_EQ(s.processed, 6u);
    EXPECT_EQ(rec2.results.count(0), 0u);
}

TEST(BatchDriver, AShardWriteFailureIsFatal) {
    BatchOptions o;
    o.shard_size = 2;
    o.progress = ProgressMode::none;
    EXPECT_THROW(
        run_sharded_batch<int>(
            6, nullptr, [](std::size_t i) { return static_cast<int>(i); },
            [](std::size_t, std::vector<std::pair<std::size_t, int>>&,
               const std::vector<ItemFailure>&) { throw Error(ErrorKind::output, "disk full"); },
            nullptr, o),
        Error);
}

TEST(BatchDriver, ProgressLinesDoNotDisturbResults) {
    BatchOptions o;
    o.shard_size = 4;
    o.progress = ProgressMode::lines;
    o.progress_interval_s = 0.01;
    Recorded rec;
    EXPECT_EQ(run(8, o, rec).processed, 8u);
}

TEST(ShardSelection, ParsesAndCombinesWithRanks) {
    const ShardSelection s = parse_shard_selection("2/5");
    EXPECT_EQ(s.index, 2u);
    EXPECT_EQ(s.count, 5u);
    for (const char* bad : {"5/5", "1", "/2", "a/b", "1/0", "-1/2"})
        EXPECT_THROW(parse_shard_selection(bad), Error) << bad;
    // Jobs of 2 with 3 ranks each: every shard has exactly one worker, inside its job.
    std::map<std::size_t, int> owners;
    for (std::size_t job = 0; job < 2; ++job)
        for (int r = 0; r < 3; ++r) {
            const ShardSelection w = combine_selection({job, 2}, r, 3);
            for (std::size_t k = 0; k < 24; ++k)
                if (w.selects(k)) {
                    ++owners[k];
                    EXPECT_TRUE((ShardSelection{job, 2}.selects(k)))
                        << "rank's shard outside its job";
                }
        }
    for (std::size_t k = 0; k < 24; ++k) EXPECT_EQ(owners[k], 1) << "shard " << k;
    EXPECT_EQ(shard_count(10, 3), 4u);
    EXPECT_EQ(format_duration(65), "1m05s");
}

}  // namespace
}  // namespace partasm::pipeline
