#!/usr/bin/env bash
# The gaps and penetration of evaluated assemblies with and without each refinement step
# (docs/assembly.md "Refinement", "Gaps and penetration, before and after").
#
#   scripts/refine-scores.sh [BUILD] OUTDIR [MODEL]   MODEL: a model folder; the bundled default without
#
# For every validation set and every STEPS, one zero-noise sample per shape (`partasm eval
# --samples 1 --seed 7 --no-inprocess --refine-steps STEPS --candidates OUTDIR/SET-STEPS.jsonl`),
# then one table per set from scripts/candidate-scores.py (the first row: no refinement).
# Environment (defaults in brackets; a set whose manifest.json is missing is left out):
#   SYNTH    synth data set, its val split [work/templates/data]
#   CORPUS   the real corpus, its val split [work/real-bench/corpus]
#   CATALOG  the default catalog, every shape [work/real-bench/default-catalog]
#   STEPS    the refinements, blank-separated
#            [none snap contact symmetry align floor snap,symmetry snap,contact,symmetry,align,floor]
# Files already in OUTDIR are kept (a run that stopped goes on). Val splits only: selection is
# made on them (docs/model-card.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
if [[ $# -gt 0 && -x "$1/partasm" ]]; then build="$1"; shift; fi
[[ $# -ge 1 && $# -le 2 ]] || { echo "usage: refine-scores.sh [BUILD] OUTDIR [MODEL]" >&2; exit 2; }
out="$1"
model=()
[[ $# -eq 2 ]] && model=(--model "$2")
steps=${STEPS:-none snap contact symmetry align floor snap,symmetry snap,contact,symmetry,align,floor}
sets=()
for s in "synth:${SYNTH:-$root/work/templates/data}:val" "corpus:${CORPUS:-$root/work/real-bench/corpus}:val" \
         "catalog:${CATALOG:-$root/work/real-bench/default-catalog}:all"; do
  IFS=: read -r name data split <<< "$s"
  [[ -f "$data/manifest.json" ]] && sets+=("$s")
done
[[ ${#sets[@]} -gt 0 ]] || { echo "refine-scores: no data set found (SYNTH, CORPUS, CATALOG)" >&2; exit 2; }
mkdir -p "$out"
for s in "${sets[@]}"; do
  IFS=: read -r name data split <<< "$s"
  files=()
  for st in $steps; do
    f="$out/$name-$st.jsonl"
    if [[ ! -f "$f" ]]; then
      # partasm forwards eval to partasm-torch (a network needs it; a library runs either way).
      "$build/partasm" -q eval "${model[@]}" --data "$data" --data-split "$split" --samples 1 \
        --seed 7 --no-inprocess --progress none --refine-steps "$st" --candidates "$f.tmp" \
        --json > /dev/null
      mv "$f.tmp" "$f"
    fi
    files+=("$f")
  done
  echo "## $name ($data, $split)"
  python3 "$root/scripts/candidate-scores.py" "${files[@]}"
  echo
done
