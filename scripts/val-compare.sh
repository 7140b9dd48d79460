#!/usr/bin/env bash
# The model-selection table of docs/model-card.md: each model on the validation sets, one
# zero-noise sample (`partasm eval --samples 1 --seed 7 --no-inprocess`), side by side.
#
#   scripts/val-compare.sh [BUILD] MODEL...      MODEL: a run folder or model.json; "default" the bundled one
#
# Environment (defaults in brackets; a set whose manifest.json is missing is left out):
#   SYNTH    synth data set, its val split [work/model/data]
#   CORPUS   the real corpus, its val split [work/real-bench/corpus]
#   CATALOG  the default catalog, every shape (docs/dataset.md: a real val set never trained on)
#            [work/real-bench/default-catalog]
#   EXTRA    more "DATA:SPLIT" pairs, blank-separated [empty]
# Prints a Markdown table: per set PA in % (pooled over parts) with the parts right of all.
# Never point it at a test split: selection is made on val splits only (docs/model-card.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
if [[ $# -gt 0 && -x "$1/partasm" ]]; then build="$1"; shift; fi
[[ $# -gt 0 ]] || { echo "usage: val-compare.sh [BUILD] MODEL..." >&2; exit 2; }
sets=()
for s in "${SYNTH:-$root/work/model/data}:val" "${CORPUS:-$root/work/real-bench/corpus}:val" \
         "${CATALOG:-$root/work/real-bench/default-catalog}:all" ${EXTRA:-}; do
  [[ -f "${s%:*}/manifest.json" ]] && sets+=("$s")
done
[[ ${#sets[@]} -gt 0 ]] || { echo "val-compare: no data set found (SYNTH, CORPUS, CATALOG)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
header="| model |"
rule="|---|"
for s in "${sets[@]}"; do
  header+=" $(basename "${s%:*}") ${s##*:} PA % (parts) |"
  rule+="---:|"
done
echo "$header"
echo "$rule"
for m in "$@"; do
  model=()
  [[ "$m" != default ]] && model=(--model "$m")
  row="| $m |"
  for s in "${sets[@]}"; do
    "$build/partasm" -q eval "${model[@]}" --data "${s%:*}" --data-split "${s##*:}" --samples 1 \
      --seed 7 --no-inprocess --progress none --json > "$tmp/eval.json"
    row+=" $(python3 - "$tmp/eval.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
parts = sum(s["parts"] for s in d["shapes"])
right = sum(round(s["pa"] * s["parts"]) for s in d["shapes"])
print(f"{100 * right / parts:.2f} ({right} of {parts})" if parts else "-")
EOF
) |"
  done
  echo "$row"
done
