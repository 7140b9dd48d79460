// TrainOptions from JSON configs and the command line, with every value checked
// (model/train/train.h).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "io/error.h"
#include "model/train/train.h"

namespace partasm::model {

std::vector<OptionSpec> train_option_specs(TrainOptions& o) {
    ModelConfig& m = o.model;
    return {
        {"architecture", "transformer | global (the B-Global baseline)", &m.architecture},
        {"encoding", "instance encoding: none | inter | intra | both", &m.encoding},
        {"layers", "encoder layers (each predicts poses)", &m.layers},
        {"d_model", "part feature / attention width", &m.d_model},
        {"heads", "attention heads", &m.heads},
        {"ff_dim", "feed-forward width in each attention layer", &m.ff_dim},
        {"points", "points per part fed to the network", &m.points},
        {"noise_dim", "per-part noise for Min-of-N (0 = none)", &m.noise_dim},
        {"max_parts", "N_max: most parts per shape, inter-class one-hot length", &m.max_parts},
        {"decoder_layers", "in-process decoder layers", &m.decoder_layers},
        {"dropout", "attention / feed-forward dropout", &m.dropout},
        {"part_order",
         "order the network sees the parts in: size (input-order independent) | dataset",
         &m.part_order},
        {"stage", "assembly | inprocess (train a decoder on a frozen encoder)", &o.stage},
        {"init",
         "trained model to start from: the frozen encoder (inprocess) or weights to fine-tune "
         "(assembly)",
         &o.init},
        {"decoder_init",
         "inprocess: a model with a decoder whose decoder weights this run's decoder starts from",
         &o.decoder_init},
        {"epochs", "training epochs", &o.epochs},
        {"batch_size", "shapes per step per process", &o.batch_size},
        {"lr", "AdamW learning rate", &o.lr},
        {"weight_decay", "AdamW weight decay", &o.weight_decay},
        {"lr_schedule", "constant | cosine | step", &o.lr_schedule},
        {"lr_step_epochs", "step schedule: epochs between decays", &o.lr_step_epochs},
        {"lr_gamma", "step schedule: decay factor", &o.lr_gamma},
        {"warmup_steps", "linear learning-rate warm-up steps", &o.warmup_steps},
        {"grad_clip", "max gradient L2 norm (0 = off)", &o.grad_clip},
        {"samples", "Min-of-N noise samples per shape", &o.samples},
        {"val_samples", "noise samples per validation shape (best SCD kept)", &o.val_samples},
        {"part_drop", "PartDrop probability of dropping each input part", &o.part_drop},
        {"augment_flip",
         "probability of turning a part's canonical frame to another valid sign choice",
         &o.augment_flip},
        {"augment_scale", "per-class, per-axis scale jitter: factors in [1 - a, 1 + a]",
         &o.augment_scale},
        {"augment_noise", "Gaussian point noise sigma (normalized units)", &o.augment_noise},
        {"augment_merge",
         "probability per shape of merging parts into groups, as real models group them by "
         "material",
         &o.augment_merge},
        {"augment_stretch",
         "per-shape stretch of the whole object along each axis: factors in [1 - a, 1 + a]",
         &o.augment_stretch},
        {"augment_mirror", "probability per shape of mirroring the object left-right (x = 0)",
         &o.augment_mirror},
        {"augment_drop",
         "probability per shape of a sub-assembly: whole classes removed, the rest re-centred",
         &o.augment_drop},
        {"slot_shuffle",
         "probability per shape of a random slot order (training; inference sorts by size)",
         &o.slot_shuffle},
        {"augment_thicken",
         "thin axes (legs, boards) of half the classes scaled by factors in [1, 1 + a]",
         &o.augment_thicken},
        {"weight_translation", "lambda_t", &o.weight_translation},
        {"weight_rotation", "lambda_r", &o.weight_rotation},
        {"weight_shape", "lambda_s", &o.weight_shape},
        {"match_points", "points per part in the matching cost", &o.match_points},
        {"shape_loss_points", "points per part in the shape Chamfer loss (0 = all)",
         &o.shape_loss_points},
        {"val_shapes", "validation shapes per pass (0 = the whole val split)", &o.val_shapes},
        {"val_every", "validate every this many epochs", &o.val_every},
        {"seed", "random seed (weights, shuffling, noise)", &o.seed},
        {"checkpoint_minutes", "minutes between checkpoints", &o.checkpoint_minutes},
        {"max_steps", "stop with a checkpoint after this many steps (0 = no limit)", &o.max_steps},
        {"max_minutes",
         "stop with a checkpoint after this many minutes of training (0 = no limit); --resume "
         "continues",
         &o.max_minutes},
        {"max_shapes", "use at most this many training shapes (0 = all)", &o.max_shapes},
        {"device", "auto | cpu | cuda", &o.device},
        {"progress", "auto (bar on a terminal, else lines) | bar | lines | none", &o.progress},
    };
}

void apply_train_config(TrainOptions& o, const nlohmann::json& config) {
    if (!config.is_object()) throw Error(ErrorKind::usage, "config: not a JSON object");
    auto specs = train_option_specs(o);
    for (auto item = config.begin(); item != config.end(); ++item) {
        const std::string key = item.key();  // not a structured binding: captured below (clang 14)
        const nlohmann::json& v = item.value();
        auto it = std::find_if(specs.begin(), specs.end(),
                               [&](const OptionSpec& s) { return s.name == key; });
        if (it == specs.end())
            throw Error(ErrorKind::usage, fmt::format("config: unknown key '{}'", key));
        std::visit(
            [&](auto* p) {
                using T = std::remove_pointer_t<decltype(p)>;
                if constexpr (std::is_same_v<T, Architecture> || std::is_same_v<T, EncodingMode>) {
                    if (!v.is_string())
                        throw Error(ErrorKind::usage,
                                    fmt::format("config: '{}' must be a string", key));
                    if constexpr (std::is_same_v<T, Architecture>)
                        *p = parse_architecture(v.get<std::string>());
                    else
                        *p = parse_encoding_mode(v.get<std::string>());
                } else if constexpr (std::is_same_v<T, std::string>) {
                    if (!v.is_string())
                        throw Error(ErrorKind::usage,
                                    fmt::format("config: '{}' must be a string", key));
                    *p = v.get<std::string>();
                } else if constexpr (std::is_same_v<T, double>) {
                    if (!v.is_number())
                        throw Error(ErrorKind::usage,
                                    fmt::format("config: '{}' must be a number", key));
                    *p = v.get<double>();
                } else {
                    if (!v.is_number_integer())
                        throw Error(ErrorKind::usage,
                                    fmt::format("config: '{}' must be an integer", key));
                    *p = v.get<T>();
                }
            },
            it->target);
    }
}

nlohmann::json train_options_json(const TrainOptions& o_in) {
    TrainOptions o = o_in;
    nlohmann::json j = nlohmann::json::object();
    for (const OptionSpec& s : train_option_specs(o))
        std::visit(
            [&](auto* p) {
                using T = std::remove_pointer_t<decltype(p)>;
                if constexpr (std::is_same_v<T, Architecture> || std::is_same_v<T, EncodingMode>)
                    j[s.name] = to_string(*p);
                else
                    j[s.name] = *p;
            },
            s.target);
    return j;
}

void validate_train_options(const TrainOptions& o) {
    auto need = [](bool ok, const char* name, const std::string& what) {
        if (!ok) throw Error(ErrorKind::usage, fmt::format("--{}: {}", name, what));
    };
    o.model.validate();
    need(o.stage == "assembly" || o.stage == "inprocess", "stage",
         "expected assembly or inprocess");
    need(o.stage != "inprocess" || !o.init.empty(), "init", "required with --stage inprocess");
    need(o.stage == "inprocess" || o.decoder_init.empty(), "decoder-init",
         "only with --stage inprocess");
    need(o.epochs >= 1, "epochs", "must be >= 1");
    need(o.batch_size >= 1, "batch-size", "must be >= 1");
    need(o.lr > 0, "lr", "must be > 0");
    need(o.weight_decay >= 0, "weight-decay", "must be >= 0");
    need(o.lr_schedule == "constant" || o.lr_schedule == "cosine" || o.lr_schedule == "step",
         "lr-schedule", "expected constant, cosine or step");
    need(o.lr_step_epochs >= 1, "lr-step-epochs", "must be >= 1");
    need(o.warmup_steps >= 0, "warmup-steps", "must be >= 0");
    need(o.grad_clip >= 0, "grad-clip", "must be >= 0");
    need(o.samples >= 1, "samples", "must be >= 1");
    need(o.val_samples >= 1, "val-samples", "must be >= 1");
    need(o.part_drop >= 0 && o.part_drop < 1, "part-drop", "must be in [0, 1)");
    need(o.augment_flip >= 0 && o.augment_flip <= 1, "augment-flip", "must be in [0, 1]");
    need(o.augment_scale >= 0 && o.augment_scale < 1, "augment-scale", "must be in [0, 1)");
    need(o.augment_noise >= 0 && o.augment_noise <= 0.1, "augment-noise", "must be in [0, 0.1]");
    need(o.augment_merge >= 0 && o.augment_merge <= 1, "augment-merge", "must be in [0, 1]");
    need(o.augment_stretch >= 0 && o.augment_stretch < 1, "augment-stretch", "must be in [0, 1)");
    need(o.augment_mirror >= 0 && o.augment_mirror <= 1, "augment-mirror", "must be in [0, 1]");
    need(o.augment_drop >= 0 && o.augment_drop <= 1, "augment-drop", "must be in [0, 1]");
    need(o.slot_shuffle >= 0 && o.slot_shuffle <= 1, "slot-shuffle", "must be in [0, 1]");
    need(o.augment_thicken >= 0 && o.augment_thicken <= 4, "augment-thicken", "must be in [0, 4]");
    need(o.match_points >= 1, "match-points", "must be >= 1");
    need(o.shape_loss_points >= 0, "shape-loss-points", "must be >= 0");
    need(o.val_shapes >= 0, "val-shapes", "must be >= 0");
    need(o.val_every >= 1, "val-every", "must be >= 1");
    need(o.checkpoint_minutes > 0, "checkpoint-minutes", "must be > 0");
    need(o.max_steps >= 0, "max-steps", "must be >= 0");
    need(o.max_minutes >= 0 && std::isfinite(o.max_minutes), "max-minutes", "must be >= 0");
    need(o.max_shapes >= 0, "max-shapes", "must be >= 0");
    need(o.device == "auto" || o.device == "cpu" || o.device == "cuda", "device",
         "expected auto, cpu or cuda");
    // "on" and "off" are the older spellings of "bar" and "none" (kept for existing configs).
    need(o.progress == "auto" || o.progress == "bar" || o.progress == "lines" ||
             o.progress == "none" || o.progress == "on" || o.progress == "off",
         "progress", "expected auto, bar, lines or none");
}

}  // namespace partasm::model
