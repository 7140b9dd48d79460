// Command-line options shared by the batch commands (preprocess, batch assemble): shard
// selection, shard size, resume and the progress display (pipeline/batch/batch_driver.h).
#pragma once

#include <CLI/CLI.hpp>
#include <cstddef>
#include <optional>
#include <string>

#include "io/error.h"
#include "pipeline/batch/batch_driver.h"

namespace partasm::cli {

struct BatchFlags {
    std::string shard = "0/1";
    std::size_t shard_size = pipeline::BatchOptions{}.shard_size;
    bool resume = false;
    std::string progress = "auto";

    /// The parsed --progress; -q turns "auto" into none.
    pipeline::ProgressMode progress_mode(bool quiet) const {
        if (quiet && progress == "auto") return pipeline::ProgressMode::none;
        return pipeline::parse_progress_mode(progress);
    }
    /// Writes the flags into the batch driver's options (threads are the caller's).
    void apply(pipeline::BatchOptions& o, bool quiet) const {
        o.shard_size = shard_size;
        o.selection = pipeline::parse_shard_selection(shard);
        o.resume = resume;
        o.progress = progress_mode(quiet);
    }
};

/// Declares --resume, --shard, --shard-size and --progress on app. `prefix` starts each help
/// text ("Batch: " where the command also has a single-input mode); `items` names what a shard
/// holds ("kits", "Shapes").
inline void add_batch_flags(CLI::App& app, BatchFlags& flags, const std::string& prefix,
                            const std::string& items) {
    app.add_flag("--resume", flags.resume,
                 prefix + (prefix.empty() ? "Keep" : "keep") +
                     " finished shards of an earlier run, do the rest");
    app.add_option("--shard", flags.shard,
                   prefix + (prefix.empty() ? "Only" : "only") +
                       " shards k with k % n == i (job arrays), as i/n")
        ->capture_default_str();
    app.add_option("--shard-size", flags.shard_size, prefix + items + " per shard")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    app.add_option("--progress", flags.progress,
                   prefix + "auto (bar on a TTY, lines otherwise), bar, lines, none")
        ->capture_default_str()
        ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
}

/// The exit of a batch that ran to its end (every input tried, failures recorded in
/// `failures_file`): 0 when nothing failed, or when some inputs succeeded and `strict` is off;
/// otherwise it throws the one Error the command ends with: the first failure's kind (so its exit
/// code) and "<what>: N of M inputs failed (failures_file); the first: <file>: <reason>".
inline int batch_exit(const std::string& what, std::size_t failed, std::size_t total,
                      const std::optional<pipeline::ItemFailure>& first,
                      const std::string& failures_file, bool strict) {
    if (failed == 0 || (!strict && failed < total)) return 0;
    std::string first_text;
    ErrorKind kind = ErrorKind::geometry;
    if (first) {
        kind = first->kind;
        first_text = first->reason.rfind(first->file, 0) == 0 || first->file.empty()
                         ? first->reason
                         : first->file + ": " + first->reason;
    }
    throw Error(kind, what + ": " + std::to_string(failed) + " of " + std::to_string(total) +
                          " inputs failed (" + failures_file + ")" +
                          (first_text.empty() ? "" : "; the first: " + first_text));
}

}  // namespace partasm::cli
