#!/usr/bin/env bash
# Regenerates the bundled default model from seeds, in one command (`make model`):
#   partasm synth  -> synthetic furniture of every category (seeded)
#   partasm preprocess -> HDF5 data set (seeded sampling)
#   partasm train  -> run folder with checkpoints, metrics.jsonl and the model files
#   partasm train --stage inprocess -> the in-process decoder on the frozen encoder (run-inprocess)
# and copies the final model files (encoder + decoder) into assets/models/default/.
#
#   scripts/make-model.sh [BUILD_DIR] [WORK_DIR]
#
# Environment (defaults in brackets):
#   SYNTH_COUNT   shapes per category [400]       SYNTH_SEED  data-set seed [2026]
#   CONFIG        training config [assets/models/default.train.json]
#   INPROCESS_CONFIG  decoder stage config [assets/models/default.inprocess.json]
#   THREADS       threads for every step [all cores]
#   MAX_STEPS     stop training after this many steps [0 = the config's epochs]; the shipped
#                 interim weights are MAX_STEPS=<step in assets/models/default/model.json>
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
config="${CONFIG:-$root/assets/models/default.train.json}"
threads="${THREADS:-$(nproc)}"
[[ -x "$partasm" ]] || { echo "make-model: $partasm not built (run make build)" >&2; exit 1; }
mkdir -p "$work"

if [[ ! -f "$work/synth/manifest.json" ]]; then
  echo "make-model: synth $count shapes per category, seed $seed" >&2
  rm -rf "$work/synth.tmp"
  "$partasm" --threads "$threads" synth --category all --count "$count" --seed "$seed" --out "$work/synth.tmp"
  mv "$work/synth.tmp" "$work/synth"
fi

echo "make-model: preprocess" >&2
"$partasm" --threads "$threads" preprocess "$work/synth" --out "$work/data" --seed "$seed" --resume --progress lines

resume=()
[[ -f "$work/run/checkpoint.safetensors" ]] && resume=(--resume)
steps=()
[[ -n "${MAX_STEPS:-}" ]] && steps=(--max-steps "$MAX_STEPS")
echo "make-model: train with $config ${resume[*]}" >&2
"$partasm" --threads "$threads" train --data "$work/data" --out "$work/run" --config "$config" \
  "${resume[@]}" "${steps[@]}"

# Stage 2: the in-process decoder (paper III-A "Decoder") on the frozen encoder of stage 1.
ip_config="${INPROCESS_CONFIG:-$root/assets/models/default.inprocess.json}"
ip_resume=()
[[ -f "$work/run-inprocess/checkpoint.safetensors" ]] && ip_resume=(--resume)
echo "make-model: train the in-process decoder with $ip_config ${ip_resume[*]}" >&2
"$partasm" --threads "$threads" train --data "$work/data" --out "$work/run-inprocess" --config "$ip_config" \
  --init "$work/run" "${ip_resume[@]}"

dest="$root/assets/models/default"
mkdir -p "$dest"
cp "$work/run-inprocess/model.json" "$work/run-inprocess/model.safetensors" "$dest/"
cp "$work/run/metrics.jsonl" "$dest/metrics.jsonl"
cp "$work/run-inprocess/metrics.jsonl" "$dest/metrics-inprocess.jsonl"
echo "make-model: wrote $dest" >&2
