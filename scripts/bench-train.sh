#!/usr/bin/env bash
# Side-by-side training throughput: partasm's C++ trainer pieces (build/bench/train_bench) and the
# same architecture in Python PyTorch (bench/train_throughput.py, Debian python3-torch), same
# threads, batch and shapes. Figures go to docs/benchmarks.md, "## Training".
# Usage: bash scripts/bench-train.sh [extra args for both, e.g. --layers 6 --points 256]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
args=(--threads 2 --batch 8 --parts 10 --points 256 --layers 6 --d-model 256 --samples 5 --steps 5 --warmup 1 "$@")
export OMP_NUM_THREADS=2
"$root/build/bench/train_bench" "${args[@]}"
# Debian python3-torch lives under /usr/bin/python3 (not a pyenv python that may shadow it).
/usr/bin/python3 "$root/bench/train_throughput.py" "${args[@]}"
