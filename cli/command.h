// The subcommand registry of the partasm executable.
//
// Each cmd_<verb>.cpp declares its options once, with CLI11, and turns them into one library
// call. It registers itself with a file-scope PARTASM_COMMAND(...) so that adding a command
// touches no other file. `--help` and docs/cli.md come from these declarations
// (scripts/gen-cli-doc.sh; tests/cli/cli_doc_test checks that they agree).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace partasm::cli {

/// Options shared by every subcommand (declared in main.cpp).
struct GlobalOptions {
    int verbose = 0;     ///< -v: per-item detail, -vv: debug
    bool quiet = false;  ///< -q: warnings and errors only
    int threads = 0;     ///< --threads: worker threads, 0 = all cores
};

/// One subcommand: `setup` declares its options on `app` and returns the function that runs it
/// (after parsing) and gives the process exit code.
struct Command {
    std::string name;
    std::string summary;
    int order = 100;  ///< position in --help and docs/cli.md
    std::function<std::function<int()>(CLI::App& app, const GlobalOptions& global)> setup;
};

std::vector<Command>& command_registry();

struct CommandRegistrar {
    explicit CommandRegistrar(Command c) { command_registry().push_back(std::move(c)); }
};

}  // namespace partasm::cli

#define PARTASM_COMMAND_CAT2(a, b) a##b
#define PARTASM_COMMAND_CAT(a, b) PARTASM_COMMAND_CAT2(a, b)
/// Registers a Command at static-initialisation time.
#define PARTASM_COMMAND(...)                                                                  \
    static ::partasm::cli::CommandRegistrar PARTASM_COMMAND_CAT(partasm_command_, __LINE__) { \
        ::partasm::cli::Command { __VA_ARGS__ }                                               \
    }
