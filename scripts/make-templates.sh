#!/usr/bin/env bash
# Makes the bundled template library, the default pose source of `partasm assemble` (docs/model.md
# "Template retrieval"), in one command (`make templates`):
#   partasm synth + preprocess -> the synthetic training data (scripts/model-data.sh, as `make model`)
#   partasm preprocess of the real furniture corpus (Sweet Home 3D libraries, docs/dataset.md)
#   partasm templates -> the train splits of both, as a library in assets/models/default/
#
#   scripts/make-templates.sh [BUILD_DIR] [WORK_DIR]
#
# Environment (defaults in brackets):
#   SYNTH_COUNT  shapes per category [400]     SYNTH_SEED  data-set seed [2026]
#   FURNITURE    the real corpus's inputs [/usr/share/sweethome3d/furniture]
#   CORPUS       the real corpus already preprocessed (--seed 7 --max-parts 20), used as it is
#                instead of WORK_DIR/corpus [empty]
#   DEST         where the library goes [assets/models/default]
#   THREADS      worker threads [all cores]
# On 2 cores (2026-12-22): synth about 1 s and its preprocessing about 2.5 min for the 2,400
# shapes, then the corpus's preprocessing when it is not given, a few seconds for the library
# itself; data already there is reused.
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
corpus="$(ensure_corpus "$work")"
"$partasm" --threads "$threads" templates --data "$work/data" --data "$corpus" -o "$dest"
echo "make-templates: wrote $dest" >&2
