// `partasm preprocess`: inputs -> shape records -> dataset shards, manifest and failures.
#include "pipeline/batch/preprocess.h"

#include <spdlog/spdlog.h>
#include <tbb/info.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/npy.h"
#include "io/partnet.h"
#include "io/sha256.h"
#include "io/version.h"
#include "pipeline/batch/distributed.h"
#include "pipeline/batch/parallel.h"
#include "pipeline/batch/preprocess_inputs.h"
#include "pipeline/geometry/reflection_symmetry.h"
#include "pipeline/random.h"

namespace partasm::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

std::string preprocess_config_json(const PreprocessOptions& o) {
    // Only what changes the output: not --out-dir, --resume, --shard, threads or progress, so that
    // every process of one dataset, and a resumed run, agree on it.
    json j;
    j["partasm_version"] = version_string();
    j["layout"] = io::kDatasetLayoutVersion;  // a resumed run never mixes shard layouts
    j["inputs"] = o.inputs;
    j["format"] = io::to_string(o.format);
    j["points"] = o.record.points;
    j["max_parts"] = o.record.max_parts;
    j["seed"] = o.seed;
    j["shard_size"] = o.shard_size;
    j["category"] = o.category;
    j["sample_mode"] = to_string(o.record.sample_mode);
    j["farthest_point"] = o.record.farthest_point;
    j["normals"] = o.record.normals;
    j["equivalence"] = {{"threshold", o.record.equivalence.threshold},
                        {"sort_extents", o.record.equivalence.sort_extents}};
    j["contacts"] = {{"squared_distance_threshold", o.record.contacts.squared_distance_threshold},
                     {"probe_points", o.record.contacts.probe_points}};
    j["import"] = {{"split", io::to_string(o.import.split)},
                   {"max_triangles_per_part", o.import.max_triangles_per_part},
                   {"min_part_area_share", o.import.min_part_area_share}};
    j["all_categories"] = o.all_categories;
    j["split_rule"] =
        "given, else fnv1a_64(shape id; furniture libraries: catalog entry id) % 100: <70 train, "
        "<80 val, else test";
    return j.dump();
}

namespace {

std::string sidecar_name(std::size_t shard) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "shard-%05zu.json", shard);
    return buf;
}

/// What a finished shard left beside its data: shard-NNNNN.json.
struct Sidecar {
    io::ManifestShard shard;
    std::vector<io::ManifestShape> shapes;
    std::vector<json> failures;
};

json failure_json(const ItemFailure& f, const std::string& id) {
    return {{"file", f.file},
            {"id", id},
            {"stage", f.stage},
            {"kind", to_string(f.kind)},
            {"reason", f.reason}};
}

/// The sidecar of shard k if it is complete and made with this configuration (with
/// `check_files`: and its files match its checksum). A sidecar of another configuration is an
/// Error(usage) when `strict_config` (resume), else treated as missing.
std::optional<Sidecar> load_sidecar(const fs::path& out, std::size_t k,
                                    const std::string& config_sha, bool check_files,
                                    bool strict_config) {
    const fs::path path = out / sidecar_name(k);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return std::nullopt;
    json j;
    try {
        j = json::parse(io::read_file(path.string()));
    } catch (const std::exception& e) {
        spdlog::warn("{}: unreadable sidecar ({}); the shard is redone", path.string(), e.what());
        return std::nullopt;
    }
    if (j.value("config_sha256", "") != config_sha) {
        if (!strict_config) return std::nullopt;
        throw Error(ErrorKind::usage,
                    path.string() +
                        ": this dataset folder was made with a different configuration; "
                        "use a new --out-dir or run without --resume");
    }
    Sidecar s;
    try {
        s.shard.index = j.at("shard").get<std::size_t>();
        s.shard.name = j.at("name").get<std::string>();
        s.shard.files = j.at("files").get<std::vector<std::string>>();
        s.shard.shape_count = j.at("shape_count").get<std::size_t>();
        s.shard.sha256 = j.at("sha256").get<std::string>();
        for (const json& x : j.at("shapes")) {
            s.shapes.push_back({x.at("id").get<std::string>(),
                                x.at("category").get<std::string>(),
                                x.at("split").get<std::string>(),
                                x.at("source").get<std::string>(),
                                k,
                                x.at("slot").get<std::size_t>(),
                                x.at("part_count").get<std::size_t>(),
                                {}});
            if (const auto a = x.find("attribution"); a != x.end())
                s.shapes.back().attribution = io::attribution_from_json(*a);
        }
        for (const json& f : j.at("failures")) s.failures.push_back(f);
    } catch (const json::exception& e) {
        spdlog::warn("{}: malformed sidecar ({}); the shard is redone", path.string(), e.what());
        return std::nullopt;
    }
    if (check_files) {
        std::vector<std::string> paths;
        for (const std::string& f : s.shard.files) paths.push_back((out / f).string());
        try {
            if (io::sha256_files(paths) != s.shard.sha256) {
                spdlog::warn("{}: checksum mismatch; the shard is redone", s.shard.name);
                return std::nullopt;
            }
        } catch (const Error&) {
            return std::nullopt;
        }
    }
    return s;
}

void remove_stale_temporaries(const fs::path& out) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out, ec)) {
        const std::string name = e.path().filename().string();
        if (name.size() > 1 && name[0] == '.' && name.find(".tmp.") != std::string::npos &&
            (name.rfind(".shard-", 0) == 0 || name.rfind(".manifest.json", 0) == 0 ||
             name.rfind(".failures.jsonl", 0) == 0)) {
            fs::remove(e.path(), ec);
        }
    }
}

/// Removes shard-NNNNN.json / shard-NNNNN.h5 with NNNNN >= `count`: left by an earlier run over
/// more inputs, they would never be part of this dataset.
void remove_shards_from(const fs::path& out, std::size_t count) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out, ec)) {
        const std::string name = e.path().filename().string();
        const std::string ext = e.path().extension().string();
        if (name.rfind("shard-", 0) != 0 || (ext != ".json" && ext != ".h5")) continue;
        const std::string digits = e.path().stem().string().substr(6);
        if (digits.empty() || digits.size() > 12 ||
            digits.find_first_not_of("0123456789") != std::string::npos)
            continue;
        if (std::stoull(digits) >= count) fs::remove(e.path(), ec);
    }
}

/// Writes manifest.json, failures.jsonl and (dgl, npy) the split lists from all sidecars.
void write_merged(const fs::path& out, const PreprocessOptions& options, const std::string& config,
                  std::size_t input_count, const std::vector<Sidecar>& sidecars) {
    io::Manifest m;
    m.format = options.format;
    m.config_json = config;
    m.input_count = input_count;
    std::string failures;
    for (const Sidecar& s : sidecars) {
        m.shards.push_back(s.shard);
        m.shapes.insert(m.shapes.end(), s.shapes.begin(), s.shapes.end());
        for (const json& f : s.failures) failures += f.dump() + "\n";
        m.failure_count += s.failures.size();
    }
    if (options.format != io::DatasetFormat::hdf5) {
        // DGL-Net's split lists, <Category>.<split>.npy with the category capitalised as its
        // loader names them (Chair.train.npy), as plain unicode arrays of the shapes' file stems
        // (the loader opens shape_data/<entry>_level3.npy); every split of every category, empty
        // ones too (the loader opens the file of the split it is given).
        std::map<std::string, std::map<std::string, std::vector<std::string>>> lists;
        for (const io::ManifestShape& s : m.shapes) {
            std::string name =
                s.category.empty() ? std::string("all") : io::dgl_file_stem(s.category);
            name[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(name[0])));
            auto& splits = lists[name];
            for (const char* split : {"train", "val", "test"}) splits[split];
            splits[s.split].push_back(io::dgl_file_stem(s.id));
        }
        for (const auto& [name, splits] : lists)
            for (const auto& [split, ids] : splits)
                io::write_file_atomic((out / (name + "." + split + ".npy")).string(),
                                      io::encode_npy_strings(ids));
    }
    io::write_file_atomic((out / "failures.jsonl").string(), failures);
    io::write_manifest((out / "manifest.json").string(), m);
}

void check_preprocess_options(const PreprocessOptions& options) {
    if (options.out.empty()) throw Error(ErrorKind::usage, "preprocess: --out-dir is required");
    if (options.inputs.empty()) throw Error(ErrorKind::usage, "preprocess: no inputs");
    if (options.record.points < 1)
        throw Error(ErrorKind::usage, "preprocess: -n must be at least 1");
    if (options.shard_size < 1)
        throw Error(ErrorKind::usage, "preprocess: --shard-size must be at least 1");
}

/// --threads, or (0) the cores shared among the ranks on this node.
void set_preprocess_threads(const PreprocessOptions& options, const DistributedScope& mpi) {
    if (options.threads == 0 && mpi.local_size() > 1)
        set_thread_count(std::max(1, tbb::info::default_concurrency() / mpi.local_size()));
    else if (options.threads > 0)
        set_thread_count(options.threads);
}

/// What every step of one preprocess run reads: the options, the inputs, the dataset folder
/// and the configuration's checksum.
struct PreprocessRun {
    const PreprocessOptions& options;
    const std::vector<InputItem>& items;
    fs::path out;
    std::string config, config_sha, prefix;
};

void create_dataset_folder(const PreprocessOptions& options) {
    const fs::path out(options.out);
    std::error_code ec;
    fs::create_directories(out, ec);
    if (!fs::is_directory(out, ec))
        throw Error(ErrorKind::output, options.out + ": cannot create the dataset folder");
}

/// On rank 0, removes what an earlier run left in the dataset folder that is not part of this one.
void clean_dataset_folder(const PreprocessRun& run, std::size_t shards,
                          const DistributedScope& mpi) {
    const PreprocessOptions& options = run.options;
    std::error_code ec;
    const bool whole_job = options.shard.count == 1;
    if (mpi.rank() == 0) {
        // Leftovers of a killed run; not with --shard i/n, whose sibling jobs may be writing.
        if (whole_job) remove_stale_temporaries(run.out);
        remove_shards_from(run.out, shards);
        if (!options.resume) fs::remove(run.out / "manifest.json", ec);
    }
}

BatchOptions preprocess_batch_options(const PreprocessOptions& options, const DistributedScope& mpi,
                                      const std::string& prefix) {
    BatchOptions batch;
    batch.shard_size = options.shard_size;
    batch.selection = combine_selection(options.shard, mpi.rank(), mpi.size());
    batch.resume = options.resume;
    batch.threads = thread_count();
    batch.progress = options.progress;
    batch.progress_interval_s = options.progress_interval_s;
    batch.unit = "shapes";
    batch.prefix = prefix;
    return batch;
}

/// Imports one input and builds its shape record.
io::ShapeRecord process_input(const PreprocessOptions& options, const InputItem& item) {
    io::Scene scene;
    std::string category = item.category;
    in_stage("import", [&] {
        if (item.kind == InputItem::Kind::partnet) {
            io::PartNetShape shape = io::import_partnet(item.path, options.import);
            scene = std::move(shape.scene);
            if (category.empty()) category = shape.category;
        } else {
            scene = io::import_scene(item.path, options.import);
        }
    });
    if (!item.attribution.library.empty())
        in_stage("parts", [&] {
            if (scene.parts.size() < 2)
                throw Error(ErrorKind::input, item.path + ": " +
                                                  std::to_string(scene.parts.size()) +
                                                  " part after merging small parts (fewer than 2)");
        });
    RecordOptions record = options.record;
    record.seed = mix64(options.seed) ^ io::fnv1a_64(item.id);
    io::ShapeRecord r;
    try {
        r = build_shape_record(scene, record);
    } catch (const StageError& e) {
        // The file goes in front of the message; the stage stays for failures.jsonl.
        throw StageError(e.stage(), e.with_context(item.path));
    }
    r.shape_id = item.id;
    r.category = category;
    r.split = item.split.empty() ? io::split_for_shape_id(item.id) : item.split;
    r.source = item.path;
    return r;
}

/// Writes shard k's data files, then its sidecar.
void write_shard(const PreprocessRun& run, std::size_t k,
                 std::vector<std::pair<std::size_t, io::ShapeRecord>>& results,
                 const std::vector<ItemFailure>& failures) {
    const PreprocessOptions& options = run.options;
    const fs::path& out = run.out;
    std::vector<io::ShapeRecord> records;
    std::vector<std::size_t> item_of;
    for (auto& [i, r] : results) {
        records.push_back(std::move(r));
        item_of.push_back(i);
    }
    const std::string name = io::shard_name(k, options.format);
    std::vector<std::string> files;
    if (options.format == io::DatasetFormat::hdf5) {
        io::write_hdf5_shard((out / name).string(), records, k);
        files = {name};
    } else if (options.format == io::DatasetFormat::npy) {
        files = io::write_npy_shapes(out.string(), records);
    } else {
        std::vector<io::PartSymmetry> symmetry;
        for (const io::ShapeRecord& r : records) {
            io::PartSymmetry& sym = symmetry.emplace_back();
            for (const io::PointMatrix& part : r.points) sym.push_back(reflection_symmetry(part));
        }
        files = io::write_dgl_shapes(out.string(), records, symmetry);
    }
    std::vector<std::string> paths;
    for (const std::string& f : files) paths.push_back((out / f).string());
    json j;
    j["config_sha256"] = run.config_sha;
    j["shard"] = k;
    j["name"] = name;
    j["files"] = files;
    j["shape_count"] = records.size();
    j["sha256"] = io::sha256_files(paths);
    json shapes = json::array();
    for (std::size_t slot = 0; slot < records.size(); ++slot) {
        const io::ShapeRecord& r = records[slot];
        json x = {{"id", r.shape_id},   {"category", r.category}, {"split", r.split},
                  {"source", r.source}, {"slot", slot},           {"part_count", r.part_count()}};
        const io::ShapeAttribution& a = run.items[item_of[slot]].attribution;
        if (!a.library.empty()) x["attribution"] = io::attribution_to_json(a);
        shapes.push_back(x);
    }
    j["shapes"] = shapes;
    json fails = json::array();
    for (const ItemFailure& f : failures) fails.push_back(failure_json(f, run.items[f.item].id));
    j["failures"] = fails;
    // Written last: its presence marks the shard complete (resume).
    io::write_file_atomic((out / sidecar_name(k)).string(), j.dump(1) + "\n");
    spdlog::debug("{}{}: {} shapes, {} failed", run.prefix, name, records.size(), failures.size());
}

// A finished shard is kept only if it holds exactly the shapes its item range has now: the
// same configuration over a folder whose files changed would otherwise keep stale shards.
bool same_items(const PreprocessRun& run, std::size_t k, const Sidecar& s) {
    const std::size_t first = k * run.options.shard_size;
    const std::size_t end = std::min(first + run.options.shard_size, run.items.size());
    std::vector<std::string> expected, found;
    for (std::size_t i = first; i < end; ++i) expected.push_back(run.items[i].id);
    for (const io::ManifestShape& x : s.shapes) found.push_back(x.id);
    for (const json& f : s.failures) found.push_back(f.value("id", ""));
    std::sort(expected.begin(), expected.end());
    std::sort(found.begin(), found.end());
    return expected == found;
}

/// Whether shard k is complete, made with this configuration and from its inputs (resume).
bool shard_done(const PreprocessRun& run, std::size_t k) {
    const std::optional<Sidecar> s = load_sidecar(run.out, k, run.config_sha, true, true);
    if (s && !same_items(run, k, *s)) {
        spdlog::warn(
            "{}{}: made from other inputs than the shard's shapes now; the shard is redone",
            run.prefix, s->shard.name);
        return false;
    }
    return s.has_value();
}

/// Reads the sidecars of all shards into `sidecars`, counts this job's shapes and failures in
/// `summary`; returns whether every shard is done.
bool collect_sidecars(const PreprocessRun& run, PreprocessSummary& summary,
                      std::vector<Sidecar>& sidecars) {
    bool complete = true;
    for (std::size_t k = 0; k < summary.shards; ++k) {
        std::optional<Sidecar> s = load_sidecar(run.out, k, run.config_sha, false, false);
        if (s && !same_items(run, k, *s)) s.reset();
        if (!s) {
            complete = false;
            continue;
        }
        ++summary.shards_done;
        if (run.options.shard.selects(k)) {
            summary.succeeded += s->shapes.size();
            summary.failed += s->failures.size();
            if (!summary.first_failure && !s->failures.empty()) {
                const json& f = s->failures.front();
                summary.first_failure =
                    ItemFailure{0, f.value("file", ""), f.value("stage", ""),
                                parse_error_kind(f.value("kind", "")).value_or(ErrorKind::geometry),
                                f.value("reason", "")};
            }
        }
        sidecars.push_back(std::move(*s));
    }
    return complete;
}

}  // namespace

PreprocessSummary run_preprocess(const PreprocessOptions& options) {
    check_preprocess_options(options);
    DistributedScope mpi;
    set_preprocess_threads(options, mpi);

    PreprocessSummary summary;
    summary.rank = mpi.rank();
    summary.ranks = mpi.size();

    DiscoverOptions discover;
    discover.category = options.category;
    discover.all_categories = options.all_categories;
    const std::vector<InputItem> items = discover_inputs(options.inputs, discover);
    summary.inputs = items.size();
    summary.shards = shard_count(items.size(), options.shard_size);

    create_dataset_folder(options);
    const std::string config = preprocess_config_json(options);
    const PreprocessRun run{
        options, items, fs::path(options.out), config, io::sha256_hex(config), mpi.log_prefix()};
    clean_dataset_folder(run, summary.shards, mpi);
    mpi.barrier();
    if (mpi.rank() == 0)
        spdlog::info("preprocess: {} shapes from {} input(s), {} shard(s) of {}{}", items.size(),
                     options.inputs.size(), summary.shards, options.shard_size,
                     mpi.size() > 1 ? ", " + std::to_string(mpi.size()) + " ranks" : std::string());

    summary.batch = run_sharded_batch<io::ShapeRecord>(
        items.size(), [&](std::size_t i) { return items[i].path; },
        [&](std::size_t i) { return process_input(options, items[i]); },
        [&](std::size_t k, std::vector<std::pair<std::size_t, io::ShapeRecord>>& results,
            const std::vector<ItemFailure>& failures) { write_shard(run, k, results, failures); },
        [&](std::size_t k) { return shard_done(run, k); },
        preprocess_batch_options(options, mpi, run.prefix));
    spdlog::info(
        "{}processed {} shapes in {} ({:.2f} shapes/s): {} ok, {} failed; {} shard(s) written, "
        "{} already done",
        run.prefix, summary.batch.processed, format_duration(summary.batch.seconds),
        summary.batch.items_per_second(), summary.batch.succeeded, summary.batch.failed,
        summary.batch.shards_written, summary.batch.shards_skipped);

    mpi.barrier();
    // Every rank reads the sidecars (so all agree on the exit status); rank 0 writes the merge.
    std::vector<Sidecar> sidecars;
    if (collect_sidecars(run, summary, sidecars)) {
        if (mpi.rank() == 0) write_merged(run.out, options, config, items.size(), sidecars);
        summary.manifest_written = true;
    } else if (mpi.rank() == 0) {
        spdlog::info(
            "{} of {} shards are done; manifest.json is written once all are (run again with "
            "--resume to merge)",
            summary.shards_done, summary.shards);
    }
    mpi.barrier();
    return summary;
}

}  // namespace partasm::pipeline
