// partasm and partasm-torch (cli/torch_binary.h): declares the global options, mounts every
// registered subcommand, and turns errors into the one-line message and exit code of docs/cli.md:
//   0 ok, 1 usage, 2 input cannot be read, 3 processing failed, 4 output cannot be written.
#include <limits>
#include <malloc.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>

#include <unistd.h>

#include "cli/command.h"
#include "cli/option_alias.h"
#include "cli/runtime.h"
#include "cli/torch_binary.h"
#include "cli/usage_hint.h"
#include "io/error.h"
#include "io/log.h"
#include "io/version.h"

namespace partasm::cli {

std::vector<Command>& command_registry() {
    static std::vector<Command> commands;
    return commands;
}

}  // namespace partasm::cli

namespace {

int print_error(const std::string& message, int code) {
    std::fprintf(stderr, "partasm: error: %s\n", message.c_str());
    return code;
}

}  // namespace

namespace {

// libtorch's OpenMP threads busy-wait between parallel regions (GNU OpenMP's default ACTIVE wait
// policy). On a machine shared with other jobs that spinning steals the cores the work needs: a
// training step measured 9x slower (docs/benchmarks.md, "## Training"). libgomp reads the policy
// once, when it is loaded, so the commands that run the network re-execute themselves with
// OMP_WAIT_POLICY=PASSIVE unless the caller chose a policy.
bool runs_network(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "train" || a == "eval" || a == "assemble") return true;
    }
    return false;
}

// Only partasm-torch loads libgomp (through libtorch); partasm's engine runs on TBB.
void passive_openmp(int argc, char** argv) {
#ifndef PARTASM_WITH_TORCH
    return;
#endif
    if (std::getenv("OMP_WAIT_POLICY") != nullptr || !runs_network(argc, argv)) return;
    setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
    execv("/proc/self/exe", argv);  // returns only on failure: then run with the default policy
}

// libtorch allocates and frees its large activations (tens of MB) on every step. glibc serves
// allocations above its mmap threshold (at most 32 MB) with fresh mmap()s, so every step
// page-faulted its buffers in again and zeroed them: a training step took 2.7 s instead of
// 1.2 s (docs/benchmarks.md, "## Training"). For the network commands, every allocation comes
// from the heap and freed memory is kept for reuse; the peak stays the same.
void keep_heap_memory(int argc, char** argv) {
    if (!runs_network(argc, argv)) return;
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
}

}  // namespace

int main(int argc, char** argv) {
    partasm::cli::set_process_arguments(argv);
#ifndef PARTASM_WITH_TORCH
    // partasm has no libtorch: train and eval (their --help included) run in partasm-torch.
    if (const std::string sub = partasm::cli::subcommand_of(argc, argv);
        sub == "train" || sub == "eval") {
        try {
            partasm::cli::exec_torch_binary();
        } catch (const partasm::Error& e) {
            return print_error(e.what(), partasm::exit_code(e.kind()));
        }
    }
#endif
    passive_openmp(argc, argv);
    keep_heap_memory(argc, argv);
    using namespace partasm;
    CLI::App app{
        "partasm: turns furniture meshes made of separate parts into assembled 3D models."};
    app.name("partasm");
    app.set_version_flag("--version",
                         std::string("partasm ") + version_string() + " (" + git_hash() + ")");
    app.require_subcommand(1);
    app.fallthrough();
    app.get_formatter()->column_width(34);

    cli::GlobalOptions global;
    app.add_flag("-v,--verbose", global.verbose, "More detail on stderr (-v per item, -vv debug)");
    app.add_flag("-q,--quiet", global.quiet, "Only warnings and errors on stderr");
    app.add_option("--threads", global.threads, "Worker threads; 0 = all cores")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);

    auto& commands = cli::command_registry();
    // By order, then by name: the registration order of file-scope registrars is the link order,
    // which differs between build generators (Ninja and Makefiles listed render, synth and train,
    // all of order 60, differently).
    std::sort(commands.begin(), commands.end(), [](const cli::Command& a, const cli::Command& b) {
        return a.order != b.order ? a.order < b.order : a.name < b.name;
    });
    std::vector<std::pair<CLI::App*, std::function<int()>>> runners;
    for (const cli::Command& c : commands) {
        CLI::App* sub = app.add_subcommand(c.name, c.summary);
        sub->get_formatter()->column_width(34);
        runners.emplace_back(sub, c.setup(*sub, global));
    }

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::vector<std::string> names;
        for (const cli::Command& c : commands) names.push_back(c.name);
        return print_error(
            cli::usage_error_message(e.what(), cli::subcommand_of(argc, argv), names),
            exit_code(ErrorKind::usage));
    }

    try {
        io::init_logging(global.verbose, global.quiet);
        for (const std::string& note : cli::deprecation_notes()) spdlog::warn("{}", note);
        cli::apply_runtime(global);
        for (auto& [sub, run] : runners)
            if (sub->parsed()) return run();
        return print_error("no command given (see partasm --help)", exit_code(ErrorKind::usage));
    } catch (const Error& e) {
        return print_error(e.what(), exit_code(e.kind()));
    } catch (const std::bad_alloc&) {
        return print_error("out of memory", exit_code(ErrorKind::geometry));
    } catch (const std::exception& e) {
        return print_error(e.what(), exit_code(ErrorKind::geometry));
    }
}
