// `partasm assemble` over many kits (a folder, list files or manifests;
// pipeline/batch/preprocess_inputs.h) into an output folder, on the batch driver
// (pipeline/batch/batch_driver.h): parallel, progress, failures recorded and skipped, resumable,
// `--shard i/n` (docs/assembly.md "Batch").
//
// Layout of OUT_DIR:
//   <id>.<format>        the assembled model of kit <id> (ids may contain folders: "chair/c_01")
//   <id>.json            its partasm.assembly/1 report (when reports is set)
//   <id>.png             its thumbnail (when thumbnails is set)
//   shards/shard-NNNNNN.json  per finished shard: {"shard", "items": [ids], "failures": [...],
//                        "unlike": [ids of kits unlike every template of a library]}, written
//                        last; a shard with this file is skipped on --resume
//   failures.jsonl       every failure of the shards this process ran and those found on disk
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/assembly/assembly.h"
#include "pipeline/batch/batch_driver.h"
#include "pipeline/batch/preprocess_inputs.h"

namespace partasm::pipeline {

struct AssembleBatchOptions {
    std::string out_dir;
    std::string format = "glb";  ///< glb, gltf or obj
    bool reports = true;         ///< write <id>.json
    bool thumbnails = false;     ///< write <id>.png
    io::ImportOptions import;
    AssembleOptions assemble;
    /// Each kit's AssembleOptions::category is its InputItem::category (the list file's column,
    /// the manifest's, or its folder's name): `assemble --out-dir --by-category`.
    bool by_category = false;
    RenderOptions thumbnail_options;
    EglOptions egl;
    BatchOptions batch;  ///< shard size, selection, resume, threads, progress
};

/// A batch's counts (pipeline/batch/batch_driver.h) and how many kits were unlike every template.
struct AssemblyBatchSummary : BatchSummary {
    /// Kits of every finished shard on disk (this run's and earlier runs' or other --shard
    /// processes') whose template library found them unlike every template it holds
    /// (io::TemplateSource::unlike: "unlike" in their reports): results likely wrong.
    std::size_t unlike = 0;
};

/// The pose provider for one kit (shared by many kits for a model; one per kit for known poses).
/// Called from worker threads.
using ProviderForItem = std::function<std::shared_ptr<PoseProvider>(const InputItem& item)>;

/// Assembles every item. Throws Error(usage) for a bad format, Error(output) when OUT_DIR or a
/// shard record cannot be written; per-kit errors become failure records.
AssemblyBatchSummary run_assembly_batch(const std::vector<InputItem>& items,
                                        const ProviderForItem& provider,
                                        const AssembleBatchOptions& options);

}  // namespace partasm::pipeline
