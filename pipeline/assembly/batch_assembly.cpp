// Batch assembly on the batch driver: many kits into a folder, with shards, resume and failures.
#include "pipeline/assembly/batch_assembly.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/export.h"

namespace partasm::pipeline {

namespace fs = std::filesystem;

namespace {

std::string shard_path(const std::string& out_dir, std::size_t shard) {
    return (fs::path(out_dir) / "shards" / fmt::format("shard-{:06d}.json", shard)).string();
}

nlohmann::ordered_json failure_json(const ItemFailure& f, const std::string& id) {
    return {{"item", f.item},
            {"id", id},
            {"file", f.file},
            {"stage", f.stage},
            {"kind", to_string(f.kind)},
            {"reason", f.reason}};
}

void make_dirs(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
        throw Error(ErrorKind::output, dir.string() + ": cannot create folder: " + ec.message());
}

}  // namespace

AssemblyBatchSummary run_assembly_batch(const std::vector<InputItem>& items,
                                        const ProviderForItem& provider,
                                        const AssembleBatchOptions& options) {
    if (options.format != "glb" && options.format != "gltf" && options.format != "obj")
        throw Error(ErrorKind::usage,
                    "--format must be glb, gltf or obj, not '" + options.format + "'");
    make_dirs(fs::path(options.out_dir) / "shards");

    // Per item, whether its kit was unlike every template (written by the item's own worker).
    std::vector<char> unlike(items.size(), 0);
    ShardedJob job;
    job.item_count = items.size();
    job.item_file = [&](std::size_t i) { return items[i].path; };
    job.process = [&](std::size_t i) {
        const InputItem& item = items[i];
        const fs::path base = fs::path(options.out_dir) / item.id;
        in_stage("output", [&] { make_dirs(base.parent_path()); });
        AssembleJob a;
        a.kit = item.path;
        a.import = options.import;
        a.output = base.string() + "." + options.format;
        if (options.thumbnails) a.thumbnail = base.string() + ".png";
        if (options.reports) a.report = base.string() + ".json";
        a.options = options.assemble;
        if (options.by_category) a.options.category = item.category;
        a.thumbnail_options = options.thumbnail_options;
        a.egl = options.egl;
        std::shared_ptr<PoseProvider> p = in_stage("model", [&] { return provider(item); });
        const AssemblyResult r = run_assembly(a, *p);
        if (const io::TemplateSource* s = r.source(); s && s->unlike) {
            unlike[i] = 1;
            spdlog::info(
                "assemble: {} is unlike every template of the model ({} -> {}, "
                "\"unlike\" in its report)",
                item.path, s->id, a.output);
        }
        spdlog::debug("assemble: {} -> {}", item.path, a.output);
    };
    job.finish_shard = [&](std::size_t shard, std::size_t first, std::size_t end,
                           const std::vector<ItemFailure>& failures) {
        nlohmann::ordered_json j;
        j["shard"] = shard;
        j["items"] = nlohmann::ordered_json::array();
        for (std::size_t i = first; i < end; ++i) j["items"].push_back(items[i].id);
        j["failures"] = nlohmann::ordered_json::array();
        for (const ItemFailure& f : failures)
            j["failures"].push_back(failure_json(f, items[f.item].id));
        j["unlike"] = nlohmann::ordered_json::array();
        for (std::size_t i = first; i < end; ++i)
            if (unlike[i]) j["unlike"].push_back(items[i].id);
        io::write_file_atomic(shard_path(options.out_dir, shard), j.dump(2) + "\n");
    };
    job.shard_done = [&](std::size_t shard) {
        return fs::exists(shard_path(options.out_dir, shard));
    };

    BatchOptions batch = options.batch;
    if (batch.unit == "items") batch.unit = "kits";
    AssemblyBatchSummary summary;
    static_cast<BatchSummary&>(summary) = run_sharded_batch(job, batch);

    // failures.jsonl and the unlike count from every shard record on disk, in shard order (also
    // those of other processes of a --shard job that have finished; records written before
    // "unlike" existed count none).
    std::string lines;
    const std::size_t shards = shard_count(items.size(), batch.shard_size);
    for (std::size_t s = 0; s < shards; ++s) {
        const std::string path = shard_path(options.out_dir, s);
        if (!fs::exists(path)) continue;
        try {
            const auto j = nlohmann::ordered_json::parse(io::read_file(path));
            for (const auto& f : j.at("failures")) lines += f.dump() + "\n";
            if (j.contains("unlike")) summary.unlike += j.at("unlike").size();
        } catch (const nlohmann::json::exception& e) {
            throw Error(ErrorKind::format, path + ": " + e.what());
        }
    }
    io::write_file_atomic((fs::path(options.out_dir) / "failures.jsonl").string(), lines);
    return summary;
}

}  // namespace partasm::pipeline
