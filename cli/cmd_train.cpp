// partasm train --data DATASET [--data DATASET2 ...] [--data-repeat N ...] --out-dir RUN [--config
// cfg.json] [--resume] [--<option> VALUE ...] Every training option comes from
// model::train_option_specs(): the flag --d-model and the config key d_model are the same option.
// Precedence: defaults < --config file < flags.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/option_alias.h"
#include "cli/torch_binary.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "model/train/train.h"

namespace partasm::cli {
namespace {

struct TrainArgs {
    model::TrainOptions options;
    std::string config;
    std::vector<std::string> data;
    std::vector<int> repeat;
    std::map<std::string, std::string> raw;  ///< option name -> value text as given
    std::map<std::string, CLI::Option*> flags;
    bool json = false;
};

std::string kebab(std::string s) {
    for (char& c : s)
        if (c == '_') c = '-';
    return s;
}

std::string default_text(const model::OptionSpec& s) {
    return std::visit(
        [](auto* p) -> std::string {
            using T = std::remove_pointer_t<decltype(p)>;
            if constexpr (std::is_same_v<T, model::Architecture> ||
                          std::is_same_v<T, model::EncodingMode>)
                return model::to_string(*p);
            else if constexpr (std::is_same_v<T, std::string>)
                return *p;
            else if constexpr (std::is_same_v<T, double>)
                return fmt::format("{:g}", *p);
            else
                return std::to_string(*p);
        },
        s.target);
}

// The given flags as a JSON config object (typed like the option table).
nlohmann::json flags_json(TrainArgs& a) {
    nlohmann::json j = nlohmann::json::object();
    for (const model::OptionSpec& s : model::train_option_specs(a.options)) {
        auto f = a.flags.find(s.name);
        if (f == a.flags.end() || f->second->count() == 0) continue;
        const std::string& text = a.raw[s.name];
        std::visit(
            [&](auto* p) {
                using T = std::remove_pointer_t<decltype(p)>;
                try {
                    std::size_t used = 0;
                    if constexpr (std::is_same_v<T, double>) {
                        j[s.name] = std::stod(text, &used);
                    } else if constexpr (std::is_same_v<T, int> ||
                                         std::is_same_v<T, std::int64_t>) {
                        j[s.name] = static_cast<std::int64_t>(std::stoll(text, &used));
                    } else {
                        j[s.name] = text;
                        used = text.size();
                    }
                    if (used != text.size()) throw std::invalid_argument(text);
                } catch (const std::logic_error&) {
                    throw Error(ErrorKind::usage,
                                fmt::format("--{} '{}': not a valid value", kebab(s.name), text));
                }
            },
            s.target);
    }
    return j;
}

PARTASM_COMMAND(
    "train", kTrainSummary, kTrainOrder,
    [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
        auto a = std::make_shared<TrainArgs>();
        app.add_option(
               "--data", a->data,
               "Preprocessed dataset folder (partasm preprocess); repeat it to train on several")
            ->required();
        app.add_option("--data-repeat", a->repeat,
                       "Copies per epoch of each --data's train split, in the order of --data "
                       "(default 1 each)")
            ->check(CLI::PositiveNumber);
        app.add_option("--out-dir", a->options.out,
                       "Run folder: metrics.jsonl, checkpoint, model.json/.safetensors (required)");
        add_deprecated_alias(app, "--out", "--out-dir", a->options.out);
        app.add_option("--config", a->config,
                       "JSON object of training options (keys as the flags, snake_case)");
        app.add_flag("--resume", a->options.resume,
                     "Continue the run in --out-dir from its checkpoint");
        app.add_flag("--json", a->json,
                     "Print the run's summary as JSON on standard output (rank 0)");
        for (const model::OptionSpec& s : model::train_option_specs(a->options)) {
            CLI::Option* opt = app.add_option("--" + kebab(s.name), a->raw[s.name], s.help);
            opt->default_str(default_text(s));
            opt->type_name(std::visit(
                [](auto* p) -> std::string {
                    using T = std::remove_pointer_t<decltype(p)>;
                    if constexpr (std::is_same_v<T, double>)
                        return "FLOAT";
                    else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::int64_t>)
                        return "INT";
                    else
                        return "TEXT";
                },
                s.target));
            a->flags[s.name] = opt;
        }
        return [a] {
            model::TrainOptions& o = a->options;
            if (o.out.empty()) throw Error(ErrorKind::usage, "train: --out-dir DIR is required");
            if (a->repeat.size() > a->data.size())
                throw Error(ErrorKind::usage, fmt::format("--data-repeat: {} values for {} --data",
                                                          a->repeat.size(), a->data.size()));
            o.data.clear();
            for (std::size_t k = 0; k < a->data.size(); ++k)
                o.data.push_back({a->data[k], k < a->repeat.size() ? a->repeat[k] : 1});
            if (!a->config.empty()) {
                const nlohmann::json cfg =
                    nlohmann::json::parse(io::read_file(a->config), nullptr, false);
                if (cfg.is_discarded())
                    throw Error(ErrorKind::usage,
                                fmt::format("--config {}: not valid JSON", a->config));
                with_context(a->config, [&] { model::apply_train_config(o, cfg); });
            }
            model::apply_train_config(o, flags_json(*a));
            const model::TrainSummary s = model::train(o);
            const std::string val = s.val_pa >= 0
                                        ? fmt::format("; val SCD {:.5f} PA {:.2f}% CA {:.2f}%",
                                                      s.val_scd, 100 * s.val_pa, 100 * s.val_ca)
                                        : std::string();
            const std::string last =
                std::isnan(s.last_loss) ? "none" : fmt::format("{:.5f}", s.last_loss);
            if (s.steps == s.start_step)
                spdlog::info(
                    "nothing to train: {} is at step {} of {} (epoch {:.1f}); last loss {}{}",
                    o.out, s.steps, s.total_steps, s.epochs, last, val);
            else
                spdlog::info(
                    "{} steps this run (steps {}..{} of {}, {} epochs completed, epoch {:.1f} of "
                    "the run{}); "
                    "last loss {}{}",
                    s.steps - s.start_step, s.start_step + 1, s.steps, s.total_steps, s.epochs_done,
                    s.epochs, s.stopped_early ? ", stopped before the last" : "", last, val);
            // Only rank 0 writes the model (WORLD_SIZE > 1: model/train/train.h).
            const char* rank = std::getenv("RANK");
            const bool rank0 = !rank || std::string(rank) == "0";
            if (rank0) spdlog::info("model: {}/model.json", o.out);
            if (rank0 && a->json) {
                const auto or_null = [](double v) {
                    return v < 0 || std::isnan(v) ? nlohmann::ordered_json()
                                                  : nlohmann::ordered_json(v);
                };
                std::cout << nlohmann::ordered_json{{"out_dir", o.out},
                                                    {"model", o.out + "/model.json"},
                                                    {"start_step", s.start_step},
                                                    {"steps", s.steps},
                                                    {"total_steps", s.total_steps},
                                                    {"epochs_done", s.epochs_done},
                                                    {"epochs", s.epochs},
                                                    {"stopped_early", s.stopped_early},
                                                    {"last_loss", or_null(s.last_loss)},
                                                    {"val_scd", or_null(s.val_scd)},
                                                    {"val_pa", or_null(s.val_pa)},
                                                    {"val_ca", or_null(s.val_ca)}}
                                 .dump(2)
                          << "\n";
            }
            return 0;
        };
    });

}  // namespace
}  // namespace partasm::cli
