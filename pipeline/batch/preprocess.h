// `partasm preprocess`: inputs -> ShapeRecords -> sharded dataset + manifest.json
// (docs/dataset.md). Sharded, resumable, parallel (TBB) and distributed (MPI ranks).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "io/import.h"
#include "pipeline/batch/batch_driver.h"
#include "pipeline/geometry/shape_record_builder.h"

namespace partasm::pipeline {

struct PreprocessOptions {
    std::vector<std::string> inputs;  ///< INPUT arguments (pipeline/batch/preprocess_inputs.h)
    std::string out;                  ///< dataset folder (created)
    io::DatasetFormat format = io::DatasetFormat::hdf5;
    RecordOptions record;    ///< per shape; record.seed is replaced per shape
    std::uint64_t seed = 0;  ///< run seed; shape seed = mix64(seed) ^ fnv1a_64(shape id)
    /// Shapes per shard. Default 64. Part of the configuration: resume needs the same value.
    std::size_t shard_size = 64;
    ShardSelection shard;  ///< --shard i/n
    bool resume = false;   ///< skip shards whose sidecar and files are complete
    std::string category;  ///< overrides every category when set
    /// Furniture libraries: keep the entries outside our categories too (--all-categories).
    bool all_categories = false;
    int threads = 0;  ///< 0: all cores (divided between MPI ranks on one node)
    ProgressMode progress = ProgressMode::automatic;
    double progress_interval_s = 10.0;
    io::ImportOptions import;
};

struct PreprocessSummary {
    std::size_t inputs = 0;       ///< shapes found in the inputs
    std::size_t shards = 0;       ///< shards of the whole dataset
    std::size_t shards_done = 0;  ///< shards finished on disk (all processes)
    /// Over the shards this job selected (--shard i/n, all MPI ranks together), counted from
    /// their sidecars: shapes written and inputs that failed.
    std::size_t succeeded = 0;
    std::size_t failed = 0;
    /// The first failure of the first shard with any (as its sidecar records it; item left 0).
    std::optional<ItemFailure> first_failure;
    bool manifest_written = false;  ///< every shard was done, manifest.json (re)written
    BatchSummary batch;             ///< what this process ran
    int rank = 0, ranks = 1;
};

/// Runs the whole preprocessing; see docs/dataset.md. Per-shape failures are recorded (shard
/// sidecars, then failures.jsonl) and do not throw. Throws Error(usage) for bad options or a
/// resume against a dataset made with another configuration, Error(input) for an input
/// argument that does not exist, Error(output) when the dataset cannot be written.
PreprocessSummary run_preprocess(const PreprocessOptions& options);

/// The configuration recorded in manifest.json (and hashed into every shard sidecar), as JSON.
std::string preprocess_config_json(const PreprocessOptions& options);

}  // namespace partasm::pipeline
