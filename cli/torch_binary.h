// The two executables (docs/architecture.md "Two executables"): `partasm` does not link
// libtorch and runs every command but train and eval itself (assemble through the torch-free
// engine); `partasm-torch` is the full CLI. `partasm train|eval ...` (and `assemble --device
// cuda`) replace the process by partasm-torch, found next to /proc/self/exe, with the same
// arguments.
#pragma once

#include <string>

namespace partasm::cli {

/// Name, summary and --help position of the commands that need libtorch, shared by their
/// definitions (cmd_train.cpp, cmd_eval.cpp) and partasm's forwarding entries.
inline constexpr const char* kTrainSummary =
    "Train the assembly network on a preprocessed dataset (docs/model.md)";
inline constexpr int kTrainOrder = 60;
inline constexpr const char* kEvalSummary =
    "Evaluate a trained model on a dataset split: SCD, PA, CA, Min-of-N, zero noise, in-process; "
    "report";
inline constexpr int kEvalOrder = 55;

/// <folder of /proc/self/exe>/partasm-torch.
std::string torch_executable();

/// Keeps argv for forwarding after parsing (call first in main).
void set_process_arguments(char** argv);

/// The first argument that is not a global option (-v, -q, --threads N, ...): the subcommand,
/// or "" when there is none.
std::string subcommand_of(int argc, char** argv);

/// Replaces the process by partasm-torch with the saved arguments. Returns only by throwing
/// Error(input) "partasm-torch (<path>): ..." when it is missing or cannot be executed.
[[noreturn]] void exec_torch_binary();

}  // namespace partasm::cli
