#!/usr/bin/env bash
# Regenerates the bundled default model from seeds, in one command (`make model`):
#   partasm synth  -> synthetic furniture of every category (seeded)
#   partasm preprocess -> HDF5 data set (seeded sampling)
#   partasm train  -> run folder with checkpoints, metrics.jsonl and the model files
#   partasm preprocess of the real furniture corpus (Sweet Home 3D libraries, docs/dataset.md)
#   partasm train --init run -> stage 1 fine-tuned on synth + the corpus's train split, with
#                      augmentations (run-mix)
#   partasm train --stage inprocess -> the in-process decoder on the frozen encoder (run-inprocess)
# and copies the final model files (encoder + decoder) into assets/models/network/.
#
#   scripts/make-model.sh [BUILD_DIR] [WORK_DIR]
#
# Environment (defaults in brackets):
#   SYNTH_COUNT   shapes per category [400]       SYNTH_SEED  data-set seed [2026]
#   CONFIG        training config [assets/models/network.train.json]
#   STAGE1_EPOCHS epoch counts stage 1 runs through in turn, each a --resume of the one before
#                 with --epochs N (which stretches the cosine schedule: a warm restart)
#                 [with the default CONFIG: "30 52", the bundled model's schedule; with another
#                 CONFIG: empty, the config's own epochs]
#   FINETUNE      1: run the fine-tuning leg on synth + the real corpus (below) and build stage 2
#                 on it, as the shipped model was made (docs/model-card.md); 0: stage 2 on stage 1
#                 directly, as the model of 2026-12-12 was [1]
#   FURNITURE     the real corpus's inputs [/usr/share/sweethome3d/furniture: scripts/install-deps.sh --data]
#   CORPUS        the real corpus already preprocessed (a folder with manifest.json, as
#                 preprocessing FURNITURE with --seed 7 --max-parts 20 makes it), used as it is
#                 instead of WORK_DIR/corpus: for a machine without the Debian package [empty]
#   CORPUS_REPEAT copies of the corpus's train split per fine-tuning epoch [4]
#   FINETUNE_CONFIG   fine-tuning config [assets/models/network.finetune.json]
#   STAGE1_INIT   a model to fine-tune instead of training stage 1 here (the shipped run used the
#                 previous bundled model, whose encoder is stage 1's result) [empty: stage 1 runs]
#   INPROCESS_CONFIG  decoder stage config [assets/models/network.inprocess.json]
#   INPROCESS_EPOCHS  decoder epochs instead of the config's [empty]
#   DECODER_INIT  a model whose decoder the new decoder starts from (--decoder-init; the shipped
#                 decoder of 2026-12-18 started from the one before, 8 epochs) [empty: random]
#   THREADS       threads for every step [all cores]
#   DEST          where the model files are copied [assets/models/network]
#   LOGS          where the training logs (metrics*.jsonl) are copied [assets/training-logs/default]
#   MAX_STEPS     stop training after this many steps [0 = the config's epochs]; the shipped
#                 interim weights are MAX_STEPS=<step in assets/models/network/model.json>
#   DEVICE        train on: auto (CUDA when this build's libtorch has it and a GPU is there),
#                 cpu or cuda [auto]
#   DEADLINE      a time budget: the Unix time at which training stops with a checkpoint (each
#                 leg gets --max-minutes up to it); the script then exits 75 and running it
#                 again resumes [empty: none]
# Exit status: 0 with the model copied to DEST; 75 when a training leg stopped before its end
# (DEADLINE or a signal; without MAX_STEPS): nothing copied, run the command again to continue.
# Long: on 2 CPU cores training takes hours. It checkpoints every few minutes; running the same
# command again resumes where it stopped (synth and preprocess are skipped when their output is
# complete), so it can run under nohup across sessions:
#   nohup scripts/make-model.sh build work/model > work/model.log 2>&1 &
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
work="${2:-$root/work/model}"
partasm="$build/partasm"
count="${SYNTH_COUNT:-400}"
seed="${SYNTH_SEED:-2026}"
if [[ -n "${CONFIG:-}" ]]; then
  config="$CONFIG"
  legs="${STAGE1_EPOCHS:-}"
else
  config="$root/assets/models/network.train.json"
  legs="${STAGE1_EPOCHS-30 52}"
fi
threads="${THREADS:-$(nproc)}"
furniture="${FURNITURE:-/usr/share/sweethome3d/furniture}"
corpus_repeat="${CORPUS_REPEAT:-4}"
ft_config="${FINETUNE_CONFIG:-$root/assets/models/network.finetune.json}"
stage1_init="${STAGE1_INIT:-}"
finetune="${FINETUNE:-1}"
[[ -x "$partasm" ]] || { echo "make-model: $partasm not built (run make build)" >&2; exit 1; }
mkdir -p "$work"

# A synth set of another generator version (docs/dataset.md "Generator versions") is made again,
# and the data preprocessed from it with it.
# shellcheck source=model-data.sh
source "$root/scripts/model-data.sh"
ensure_synth_data "$work"

steps=()
[[ -n "${MAX_STEPS:-}" ]] && steps=(--max-steps "$MAX_STEPS")
[[ -n "${DEVICE:-}" ]] && steps+=(--device "$DEVICE")

# One training leg: partasm train with ARGS, the time left to DEADLINE as --max-minutes; stops
# the script (exit 75) when the leg ended before its last step, except under MAX_STEPS (interim
# weights carry on to the next leg, as documented above).
train_leg() {
  local budget=()
  if [[ -n "${DEADLINE:-}" ]]; then
    local left=$(( DEADLINE - $(date +%s) ))
    if (( left <= 0 )); then
      echo "make-model: time budget spent; run again to continue" >&2
      exit 75
    fi
    budget=(--max-minutes "$(awk -v s="$left" 'BEGIN { printf "%.3f", s / 60 }')")
  fi
  local summary
  summary="$("$partasm" --threads "$threads" train "$@" "${steps[@]}" "${budget[@]}" --json)"
  if [[ -z "${MAX_STEPS:-}" ]] && grep -q '"stopped_early": true' <<< "$summary"; then
    echo "make-model: training stopped before its end (checkpoint written); run again to continue" >&2
    exit 75
  fi
}
if [[ -z "$stage1_init" ]]; then
  # One leg per entry of STAGE1_EPOCHS (or one with the config's epochs); a finished leg resumes
  # as a no-op, so running the script again continues wherever it stopped.
  read -r -a legs_arr <<< "$legs"
  [[ ${#legs_arr[@]} -gt 0 ]] || legs_arr=("")
  for epochs in "${legs_arr[@]}"; do
    resume=()
    [[ -f "$work/run/checkpoint.safetensors" ]] && resume=(--resume)
    ep=()
    [[ -n "$epochs" ]] && ep=(--epochs "$epochs")
    echo "make-model: train with $config ${ep[*]} ${resume[*]}" >&2
    train_leg --data "$work/data" --out-dir "$work/run" --config "$config" "${ep[@]}" "${resume[@]}"
  done
  stage1_init="$work/run"
fi

mix_data=(--data "$work/data")
encoder="$stage1_init"
if [[ "$finetune" == 1 ]]; then
  # Stage 1, fine-tuned on synth and the real corpus's train split (upweighted CORPUS_REPEAT
  # times), with the augmentations of FINETUNE_CONFIG. The corpus is preprocessed as the real
  # benchmark's (same seed and part limit); its split is fixed by entry id, so the benchmark's val
  # and test shapes are never trained on. (Also tried, and worse on the val splits: the synth
  # shapes split by material and the corpus of every category; docs/model-card.md.)
  corpus="$(ensure_corpus "$work")"
  mix_data=(--data "$work/data" --data "$corpus" --data-repeat 1 --data-repeat "$corpus_repeat")
  mix_resume=()
  [[ -f "$work/run-mix/checkpoint.safetensors" ]] && mix_resume=(--resume)
  echo "make-model: fine-tune $stage1_init with $ft_config ${mix_resume[*]}" >&2
  train_leg "${mix_data[@]}" --out-dir "$work/run-mix" --config "$ft_config" --init "$stage1_init" \
    "${mix_resume[@]}"
  encoder="$work/run-mix"
fi

# Stage 2: the in-process decoder (paper III-A "Decoder") on the frozen encoder of stage 1.
ip_config="${INPROCESS_CONFIG:-$root/assets/models/network.inprocess.json}"
ip_resume=()
[[ -f "$work/run-inprocess/checkpoint.safetensors" ]] && ip_resume=(--resume)
ip_extra=()
[[ -n "${INPROCESS_EPOCHS:-}" ]] && ip_extra+=(--epochs "$INPROCESS_EPOCHS")
[[ -n "${DECODER_INIT:-}" ]] && ip_extra+=(--decoder-init "$DECODER_INIT")
echo "make-model: train the in-process decoder with $ip_config ${ip_extra[*]} ${ip_resume[*]}" >&2
train_leg "${mix_data[@]}" --out-dir "$work/run-inprocess" --config "$ip_config" --init "$encoder" \
  "${ip_extra[@]}" "${ip_resume[@]}"

dest="${DEST:-$root/assets/models/network}"
mkdir -p "$dest"
cp "$work/run-inprocess/model.json" "$work/run-inprocess/model.safetensors" "$dest/"
# The training logs are data about the model, not part of it: kept apart, not installed.
logs="${LOGS:-$root/assets/training-logs/default}"
mkdir -p "$logs"
[[ -f "$work/run/metrics.jsonl" ]] && cp "$work/run/metrics.jsonl" "$logs/metrics.jsonl"
[[ "$finetune" == 1 ]] && cp "$work/run-mix/metrics.jsonl" "$logs/metrics-finetune.jsonl"
cp "$work/run-inprocess/metrics.jsonl" "$logs/metrics-inprocess.jsonl"
echo "make-model: wrote $dest and $logs" >&2
