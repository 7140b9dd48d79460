#!/usr/bin/env bash
# The encoding ablation of the model card (paper Table II: no encoding / inter only / intra
# only / both) and the B-Global baseline, all trained the same way: the default model's config
# (assets/models/network.train.json) on the data set of `make model`, with a shorter schedule
# (EPOCHS, the full cosine schedule over it), then `partasm eval --ablation` over the runs.
#
#   scripts/train-ablation.sh [BUILD_DIR] [WORK_DIR]
#
# Environment (defaults in brackets):
#   EPOCHS   epochs per variant [3]         VARIANTS  [none inter intra both global]
#   SAMPLES  Min-of-N samples in eval [10]  THREADS   [all cores]
#   DATA     preprocessed data set [WORK_DIR/../model/data, i.e. work/model/data]
# Output: WORK_DIR/<variant>/ run folders (resumable: rerun the same command), and
# WORK_DIR-report/report.{md,json,html} and WORK_DIR-report.md. Measured times: docs/model-card.md ("Ablation").
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
work="${2:-$root/work/ablation}"
partasm="$build/partasm"
epochs="${EPOCHS:-3}"
samples="${SAMPLES:-10}"
threads="${THREADS:-$(nproc)}"
data="${DATA:-$root/work/model/data}"
read -r -a variants <<< "${VARIANTS:-none inter intra both global}"
config="$root/assets/models/network.train.json"
[[ -x "$partasm" ]] || { echo "train-ablation: $partasm not built (run make build)" >&2; exit 1; }
[[ -f "$data/manifest.json" ]] || { echo "train-ablation: $data has no manifest.json (run make model first)" >&2; exit 1; }
mkdir -p "$work"

for v in "${variants[@]}"; do
  run="$work/$v"
  args=(--epochs "$epochs")
  case "$v" in
    none|inter|intra|both) args+=(--encoding "$v") ;;
    global) args+=(--architecture global) ;;
    *) echo "train-ablation: unknown variant '$v'" >&2; exit 2 ;;
  esac
  resume=()
  [[ -f "$run/checkpoint.safetensors" ]] && resume=(--resume)
  echo "train-ablation: $v (${args[*]}) ${resume[*]}" >&2
  start=$(date +%s)
  "$partasm" --threads "$threads" train --data "$data" --out-dir "$run" --config "$config" "${args[@]}" "${resume[@]}" --progress off
  echo "train-ablation: $v trained in $(( $(date +%s) - start )) s" >&2
done

echo "train-ablation: eval --ablation (Min-of-$samples, test split)" >&2
start=$(date +%s)
"$partasm" --threads "$threads" eval --ablation --model "$work" --data "$data" --data-split test \
  --samples "$samples" --no-inprocess --gallery 0 --report "$work-report" > "$work-report.md"
echo "train-ablation: evaluated in $(( $(date +%s) - start )) s; table: $work-report.md" >&2
