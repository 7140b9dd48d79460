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
#   LOO      "DATA:SPLIT" pairs a template library was made of, evaluated with --leave-one-out
#            (each shape's own template left out: docs/evaluation.md), blank-separated; the
#            real corpus's train split as `make templates` preprocesses it is the largest real val
#            set [work/templates/corpus-all:train; LOO= for none]. A model that is not a library
#            made of it gets "-" there.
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
for s in ${LOO-$root/work/templates/corpus-all:train}; do
  [[ -f "${s%:*}/manifest.json" ]] && sets+=("$s:loo")
done
[[ ${#sets[@]} -gt 0 ]] || { echo "val-compare: no data set found (SYNTH, CORPUS, CATALOG, EXTRA, LOO)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
header="| model |"
rule="|---|"
# A set is DATA:SPLIT, or DATA:SPLIT:loo for a leave-one-out one.
set_data() { local s="${1%:loo}"; echo "${s%:*}"; }
set_split() { local s="${1%:loo}"; echo "${s##*:}"; }
for s in "${sets[@]}"; do
  loo=""
  [[ "$s" == *:loo ]] && loo=" left one out"
  header+=" $(basename "$(set_data "$s")") $(set_split "$s")$loo PA % (parts) |"
  rule+="---:|"
done
echo "$header"
echo "$rule"
for m in "$@"; do
  model=()
  [[ "$m" != default ]] && model=(--model "$m")
  row="| $m |"
  for s in "${sets[@]}"; do
    flags=()
    [[ "$s" == *:loo ]] && flags=(--leave-one-out)
    if ! "$build/partasm" -q eval "${model[@]}" --data "$(set_data "$s")" \
        --data-split "$(set_split "$s")" --samples 1 --seed 7 --no-inprocess --progress none \
        --json "${flags[@]}" > "$tmp/eval.json" 2> "$tmp/eval.err"; then
      # Only a leave-one-out set may refuse a model (a network, another library); anything
      # else is an error.
      [[ "$s" == *:loo ]] && grep -q -- '--leave-one-out' "$tmp/eval.err" ||
        { cat "$tmp/eval.err" >&2; exit 1; }
      row+=" - |"
      continue
    fi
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
