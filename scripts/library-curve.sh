#!/usr/bin/env bash
# The template library's learning curve (docs/model-card.md, "What limits it"): how many real
# furniture kits come out right as the library holds more real designs. For each fraction F of
# KEEP, a library of the whole synth train split and the fraction F of the real corpus's train
# split (`partasm templates --keep 1 F`, the shapes drawn by a hash of their id: each fraction's
# designs are a subset of the next one's), with the bundled library's options, is evaluated with
# one zero-noise sample (`partasm eval --samples 1 --seed 7 --no-inprocess`) on
#   - the real corpus's train split, every shape with its own template left out
#     (`--leave-one-out`: a kept shape copies the nearest other design, a dropped one the nearest
#     design of the library), furniture and `other` apart,
#   - the corpus's val split and the default catalog (real val sets no library holds).
# Val sets only: never point it at a test split.
#
#   scripts/library-curve.sh [BUILD_DIR] [OUT_DIR]
#
# Environment (defaults in brackets): SYNTH [work/templates/data], CORPUS_ALL [work/templates/corpus-all]
# (the two data sets `make templates` reads, scripts/make-templates.sh), CORPUS [work/real-bench/corpus],
# CATALOG [work/real-bench/default-catalog] (a set whose manifest.json is missing is left out),
# KEEP ["0 0.25 0.5 0.75 1"], KEEP_SYNTH [1: the synth fraction of every library], THREADS [all cores].
# Prints a Markdown table (also OUT_DIR/curve.md [work/library-curve]); libraries and eval reports
# stay in OUT_DIR.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/work/library-curve}"
partasm="$build/partasm"
synth="${SYNTH:-$root/work/templates/data}"
corpus_all="${CORPUS_ALL:-$root/work/templates/corpus-all}"
corpus="${CORPUS:-$root/work/real-bench/corpus}"
catalog="${CATALOG:-$root/work/real-bench/default-catalog}"
keeps="${KEEP:-0 0.25 0.5 0.75 1}"
keep_synth="${KEEP_SYNTH:-1}"
threads="${THREADS:-$(nproc)}"
[[ -x "$partasm" ]] || { echo "library-curve: $partasm not built (run make build)" >&2; exit 1; }
for d in "$synth" "$corpus_all"; do
  [[ -f "$d/manifest.json" ]] || { echo "library-curve: $d/manifest.json missing (make templates makes it)" >&2; exit 1; }
done
mkdir -p "$out"

ev() { "$partasm" -q --threads "$threads" eval --samples 1 --seed 7 --no-inprocess --progress none --gallery 0 --json "$@"; }
{
  echo "| real train designs kept | templates | corpus train left one out, furniture: parts right (per shape) | ... \`other\` | corpus val | default catalog |"
  echo "|---|---:|---:|---:|---:|---:|"
} > "$out/curve.md"
for f in $keeps; do
  lib="$out/lib-$f"
  "$partasm" -q --threads "$threads" templates --data "$synth" --data "$corpus_all" --keep "$keep_synth" "$f" \
    --request-only other --request-only-cost 0.3 -o "$lib"
  # A library that holds none of the corpus (F = 0) has no own template to leave out.
  loo=(--leave-one-out)
  [[ "$(python3 -c 'import sys; print(float(sys.argv[1]) > 0)' "$f")" == True ]] || loo=()
  ev --model "$lib" --data "$corpus_all" --data-split train "${loo[@]}" > "$lib/loo.json"
  [[ -f "$corpus/manifest.json" ]] && ev --model "$lib" --data "$corpus" --data-split val > "$lib/val.json"
  [[ -f "$catalog/manifest.json" ]] && ev --model "$lib" --data "$catalog" --data-split all > "$lib/catalog.json"
  python3 - "$lib" "$f" >> "$out/curve.md" <<'PY'
import json, os, sys
lib, f = sys.argv[1], sys.argv[2]
def cell(name, want=None):
    path = os.path.join(lib, name)
    if not os.path.exists(path):
        return "-"
    shapes = [s for s in json.load(open(path))["shapes"]
              if want is None or (s["category"] == "other") == (want == "other")]
    parts = sum(s["parts"] for s in shapes)
    right = sum(round(s["pa"] * s["parts"]) for s in shapes)
    per_shape = 100.0 * sum(s["pa"] for s in shapes) / max(len(shapes), 1)
    return f"{right} of {parts} ({per_shape:.1f} %)"
model = json.load(open(os.path.join(lib, "model.json")))
print(f"| {f} | {model['dataset']['shapes']} | {cell('loo.json', 'furniture')} | "
      f"{cell('loo.json', 'other')} | {cell('val.json')} | {cell('catalog.json')} |")
PY
done
cat "$out/curve.md"
