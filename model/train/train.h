// `partasm train`: training the assembly network on a preprocessed dataset (docs/model.md).
//
// Every training option is declared once, in train_option_specs(): the CLI flags
// (--d-model) and the JSON config keys (d_model) both come from it, so they cannot drift.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "model/engine/model_config.h"

namespace partasm::model {

/// One training data set and how often each of its train shapes is seen per epoch.
struct DataSource {
    std::string path;  ///< dataset folder (manifest.json), io/dataset.h
    int repeat = 1;    ///< copies of its train split per epoch (upweighting; >= 1)
};

struct TrainOptions {
    /// The data sets (at least one): their train splits are concatenated, each `repeat` times per
    /// epoch; their val splits are joined (val_shapes from each) and also reported one by one.
    std::vector<DataSource> data;
    std::string out;      ///< run folder: metrics.jsonl, checkpoint.safetensors, model.*
    bool resume = false;  ///< continue from out/checkpoint.safetensors

    ModelConfig model;  ///< architecture (architecture, layers, d_model, ... see ModelConfig)

    std::string stage = "assembly";  ///< "assembly" or "inprocess" (decoder on a frozen encoder)
    /// A trained model (run folder or model.json) to start from. inprocess: the frozen encoder
    /// (required). assembly: its encoder's weights and architecture, fine-tuned (optional).
    std::string init;
    /// inprocess only, optional: a model with an in-process decoder (decoder options equal to
    /// this run's) whose decoder weights this run's decoder starts from instead of random ones,
    /// e.g. to retrain a shipped decoder on a fine-tuned encoder in fewer epochs.
    std::string decoder_init;
    int epochs = 1000;                   ///< paper IV-B
    int batch_size = 64;                 ///< shapes per step per process
    double lr = 1.5e-4;                  ///< AdamW learning rate (paper IV-B)
    double weight_decay = 1e-4;          ///< AdamW weight decay
    std::string lr_schedule = "cosine";  ///< "constant", "cosine" (to 0 at the last step), "step"
    int lr_step_epochs = 100;            ///< "step": multiply by lr_gamma every this many epochs
    double lr_gamma = 0.5;               ///< "step" factor
    int warmup_steps = 0;                ///< linear warm-up from 0
    double grad_clip = 0.0;              ///< max global gradient L2 norm; 0 = off
    int samples = 5;                     ///< Min-of-N noise samples per shape
    int val_samples = 1;                 ///< noise samples per validation shape (best by SCD)
    double part_drop = 0.0;              ///< PartDrop probability (paper III-A; 0.2 for in-process)
    // Label-preserving augmentations of the training shapes (docs/model.md "Augmentations"),
    // drawn anew for every step from the seed and the step: a resumed run repeats them.
    double augment_flip = 0.0;   ///< probability a part's canonical frame is replaced by one of its
                                 ///< three other equally valid sign choices (a 180-degree turn)
    double augment_scale = 0.0;  ///< each canonical axis of each equivalence class scaled by a
                                 ///< factor uniform in [1 - a, 1 + a] (same for the whole class)
    double augment_noise =
        0.0;  ///< Gaussian surface noise on every point (normalized units, sigma)
    double augment_merge =
        0.0;  ///< probability per shape of merging parts into material-like groups
    double augment_stretch = 0.0;  ///< the whole object stretched along each of its axes by a
                                   ///< factor uniform in [1 - a, 1 + a] (per shape)
    double augment_mirror = 0.0;   ///< probability per shape of mirroring the object left-right
    double augment_drop = 0.0;     ///< probability per shape of training on a sub-assembly (whole
                                   ///< classes removed, the rest re-centred and renormalized)
    double slot_shuffle = 0.0;  ///< probability per shape that its size-sorted parts are put in a
                                ///< random order (training only; inference keeps the size order)
    double augment_thicken = 0.0;     ///< thin canonical axes of half the classes scaled by a
                                      ///< factor uniform in [1, 1 + a] (legs and boards thicker)
    double weight_translation = 1.0;  ///< lambda_t
    double weight_rotation = 10.0;    ///< lambda_r
    double weight_shape = 1.0;        ///< lambda_s
    int match_points = 100;           ///< points per part in the Hungarian matching cost
    int shape_loss_points = 0;        ///< points per part in the shape Chamfer loss (0 = all)
    int val_shapes = 256;             ///< validation shapes used (first of the val split; 0 = all)
    int val_every = 1;                ///< validate every this many epochs
    std::int64_t seed = 0;            ///< weights, shuffling, noise
    double checkpoint_minutes = 5.0;  ///< checkpoint interval (also at the end and on stop)
    std::int64_t max_steps = 0;       ///< stop (with a checkpoint) after this step; 0 = no limit
    double max_minutes = 0.0;         ///< stop (with a checkpoint) after this many minutes of this
                                      ///< invocation's training loop (a time budget); 0 = no limit
    std::int64_t max_shapes = 0;      ///< use at most this many training shapes; 0 = all
    std::string device = "auto";      ///< "auto" (CUDA when available), "cpu", "cuda"
    std::string progress =
        "auto";  ///< "bar", "lines" (one every 10 s), "none"; "auto": bar on a
                 ///< TTY, else lines (as the batch commands); "on"/"off" = bar/none
};

/// One entry of the option table: snake_case name (JSON key; the CLI flag is the kebab-case
/// spelling), help text, and where the value lives.
struct OptionSpec {
    std::string name;
    std::string help;
    std::variant<int*, std::int64_t*, double*, std::string*, Architecture*, EncodingMode*> target;
};

/// The table of every training option, pointing into `options`.
std::vector<OptionSpec> train_option_specs(TrainOptions& options);

/// Applies a JSON config object ({"layers": 4, "encoding": "both", ...}). An unknown key or a value
/// of the wrong type throws Error(usage) naming the key.
void apply_train_config(TrainOptions& options, const nlohmann::json& config);

/// All options of the table as a JSON object (written to the run's config and the model file).
nlohmann::json train_options_json(const TrainOptions& options);

/// Checks value ranges and choices; throws Error(usage) naming the option.
void validate_train_options(const TrainOptions& options);

struct TrainSummary {
    std::int64_t steps = 0;        ///< the run's optimiser steps at the end (all invocations)
    std::int64_t start_step = 0;   ///< the step this invocation started at (0, or the resumed one)
    std::int64_t total_steps = 0;  ///< the run's schedule: steps per epoch x epochs
    int epochs_done = 0;           ///< epochs completed by this invocation
    double epochs = 0.0;           ///< the run's epochs at the end (steps / steps per epoch)
    /// Loss of the run's last step: this invocation's, or (when it trained nothing) the last one
    /// logged before; NaN when there is none.
    double last_loss = 0.0;
    double val_scd = -1, val_pa = -1, val_ca = -1;  ///< last validation (-1: none)
    bool stopped_early = false;  ///< ended before the last step: max_steps, max_minutes, a signal
};

/// Trains (single process, or one rank of a distributed job when WORLD_SIZE > 1 in the
/// environment: MASTER_ADDR, MASTER_PORT, WORLD_SIZE, RANK as torchrun/Slurm set them).
/// Rank 0 writes out/metrics.jsonl, out/checkpoint.safetensors and, at the end, out/model.json +
/// out/model.safetensors. Throws Error(usage) for bad options or an existing run without
/// --resume, Error(input/format) for the dataset, Error(format) for a checkpoint that does not fit.
TrainSummary train(const TrainOptions& options);

/// Whether this build can train with several processes (c10d gloo compiled in).
bool distributed_available();

/// Sets libtorch's intra-op thread count (0 = leave libtorch's default). Called from
/// cli/runtime.cpp with --threads.
void set_thread_count(int threads);

}  // namespace partasm::model
