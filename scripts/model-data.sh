#!/usr/bin/env bash
# The training data both bundled models are made from, sourced by scripts/make-model.sh (the
# network) and scripts/make-templates.sh (the template library):
#   ensure_synth_data WORK   WORK/synth (partasm synth of every category, the current generator;
#                            made again when another generator version made it) and WORK/data
#                            (partasm preprocess of it, --resume)
#   ensure_corpus WORK       the real furniture corpus preprocessed (Sweet Home 3D libraries,
#                            docs/dataset.md "The corpus"): $CORPUS when set, else WORK/corpus;
#                            prints its folder
#   ensure_corpus WORK all   the same libraries with every category (--all-categories, the
#                            entries outside ours as "other"): $CORPUS_ALL when set, else
#                            WORK/corpus-all (one made before "other", 2026-12-24, is made again)
# Expects $partasm, $threads, $count, $seed and $furniture set by the caller.

generator_of() { grep -o '"generator": *"[^"]*"' "$1" | head -n 1; }
stale_dataset() { [[ -f "$1/manifest.json" ]] && ! grep -Eq '^  "version": 2,?$' "$1/manifest.json"; }

ensure_synth_data() {
  local work="$1" probe="$1/synth.probe"
  mkdir -p "$work"
  rm -rf "$probe"
  "$partasm" -q synth --count 0 --out-dir "$probe"
  if [[ -f "$work/synth/manifest.json" ]] &&
     [[ "$(generator_of "$work/synth/manifest.json")" != "$(generator_of "$probe/manifest.json")" ]]; then
    echo "model-data: $work/synth was made by another generator version; making it again" >&2
    rm -rf "$work/synth" "$work/data"
  fi
  rm -rf "$probe"
  if [[ ! -f "$work/synth/manifest.json" ]]; then
    echo "model-data: synth $count shapes per category, seed $seed" >&2
    rm -rf "$work/synth.tmp"
    "$partasm" --threads "$threads" synth --category all --count "$count" --seed "$seed" --out-dir "$work/synth.tmp"
    mv "$work/synth.tmp" "$work/synth"
  fi
  if stale_dataset "$work/data"; then
    echo "model-data: $work/data has an older shard layout; preprocessing it again" >&2
    rm -rf "$work/data"
  fi
  echo "model-data: preprocess" >&2
  "$partasm" --threads "$threads" preprocess "$work/synth" --out-dir "$work/data" --seed "$seed" --resume --progress lines
}

ensure_corpus() {
  local work="$1" name=corpus env=CORPUS flags=()
  if [[ "${2:-}" == all ]]; then name=corpus-all env=CORPUS_ALL flags=(--all-categories); fi
  local given="${!env:-}" corpus
  corpus="${given:-$work/$name}"
  if [[ -n "$given" ]]; then
    [[ -f "$corpus/manifest.json" ]] || { echo "model-data: $env=$corpus has no manifest.json" >&2; return 1; }
  else
    stale_dataset "$corpus" && rm -rf "$corpus"
    # Entries outside our categories had an empty category before they were "other".
    [[ -f "$corpus/manifest.json" && ${#flags[@]} -gt 0 ]] &&
      [[ "$(grep -c '"category": ""' "$corpus/manifest.json")" -gt 1 ]] && rm -rf "$corpus"
  fi
  if [[ ! -f "$corpus/manifest.json" ]]; then
    [[ -e "$furniture" ]] || { echo "model-data: $furniture not found (scripts/install-deps.sh --data)" >&2; return 1; }
    echo "model-data: preprocess the real corpus $furniture ${flags[*]}" >&2
    rm -rf "$corpus"
    "$partasm" --threads "$threads" preprocess "$furniture" --out-dir "$corpus" --seed 7 --max-parts 20 \
      "${flags[@]}" --progress lines >&2 || [[ -f "$corpus/manifest.json" ]]
  fi
  echo "$corpus"
}
