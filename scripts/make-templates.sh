#!/usr/bin/env bash
# Makes the bundled template library, the default pose source of `partasm assemble` (docs/model.md
# "Template retrieval"), in one command (`make templates`):
#   partasm synth + preprocess -> the synthetic training data (scripts/model-data.sh, as `make model`)
#   partasm preprocess of the real corpus, every category (Sweet Home 3D libraries,
#     --all-categories, docs/dataset.md): furniture, and doors, windows, kitchens, ... as "other"
#   partasm templates -> the train splits of both, as a library in assets/models/default/; the
#     "other" templates compete for a kit of no category only when they are 0.3 per part more
#     alike than every furniture template (--request-only other --request-only-cost 0.3)
#
#   scripts/make-templates.sh [BUILD_DIR] [WORK_DIR]
#
# Environment (defaults in brackets):
#   SYNTH_COUNT  shapes per category [400]     SYNTH_SEED  data-set seed [2026]
#   FURNITURE    the real corpus's inputs [/usr/share/sweethome3d/furniture]
#   CORPUS_ALL   the real corpus of every category already preprocessed (--seed 7 --max-parts 20
#                --all-categories), used as it is instead of WORK_DIR/corpus-all [empty]
#   DEST         where the library goes [assets/models/default]
#   THREADS      worker threads [all cores]
# On 2 cores (2026-12-22): synth about 1 s and its preprocessing about 2.5 min for the 2,400
# shapes, then the corpus's preprocessing when it is not given (820 entries of every category,
# 568 shapes: 165 s on one thread, 2026-12-24), a few seconds for the library itself; data
# already there is reused.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
work="${2:-$root/work/templates}"
partasm="$build/partasm"
count="${SYNTH_COUNT:-400}"
seed="${SYNTH_SEED:-2026}"
threads="${THREADS:-$(nproc)}"
furniture="${FURNITURE:-/usr/share/sweethome3d/furniture}"
dest="${DEST:-$root/assets/models/default}"
[[ -x "$partasm" ]] || { echo "make-templates: $partasm not built (run make build)" >&2; exit 1; }
# shellcheck source=model-data.sh
source "$root/scripts/model-data.sh"

ensure_synth_data "$work"
corpus="$(ensure_corpus "$work" all)"
"$partasm" --threads "$threads" templates --data "$work/data" --data "$corpus" --request-only other \
  --request-only-cost 0.3 -o "$dest"
echo "make-templates: wrote $dest" >&2
