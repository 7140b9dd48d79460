// partasm (without libtorch): train and eval are listed in --help and run by partasm-torch
// (cli/torch_binary.h). main() forwards them before parsing, so `partasm train --help` shows
// partasm-torch's own help; these entries only describe them.
#include "cli/command.h"
#include "cli/torch_binary.h"

namespace partasm::cli {

namespace {

std::function<int()> forward(CLI::App& app) {
    app.allow_extras();
    app.prefix_command();
    return []() -> int { exec_torch_binary(); };
}

}  // namespace

PARTASM_COMMAND("train", kTrainSummary, kTrainOrder,
                [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
                    return forward(app);
                });
PARTASM_COMMAND("eval", kEvalSummary, kEvalOrder,
                [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
                    return forward(app);
                });

}  // namespace partasm::cli
