#!/bin/sh
# Training-step throughput of two train_bench builds side by side, runs interleaved (A, B, A, B,
# ...) so that machine noise falls on both alike; the median of N runs of each (every run: its
# own warm-up step, then --steps timed steps; train_bench prints one JSON line), with the heap
# settings partasm's network commands use (cli/main.cpp) and OpenMP's passive wait. Prints the
# CPU (bench/cpu_kernels.sh) first. docs/benchmarks.md "Training".
#   Usage: bench/train_step_ab.sh TRAIN_BENCH_A TRAIN_BENCH_B [N] [train_bench args...]
# e.g. bench/train_step_ab.sh /tmp/old/train_bench build/bench/train_bench 5 --threads 2 \
#        --batch 16 --parts 10 --points 256 --layers 4 --d-model 128 --samples 3 --shape-points 128
set -eu
A=$1; B=$2; N=${3:-5}; shift 2; [ $# -gt 0 ] && shift
root=$(cd "$(dirname "$0")/.." && pwd)
. "$root/bench/cpu_kernels.sh"
DIR=$(mktemp -d); trap 'rm -rf "$DIR"' EXIT
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=2147483647 OMP_WAIT_POLICY=PASSIVE
for i in $(seq "$N"); do
  for tag in A B; do
    exe=$A; [ "$tag" = B ] && exe=$B
    printf '%s ' "$tag" >> "$DIR/all"
    "$exe" --steps 3 --warmup 1 "$@" | tail -n 1 >> "$DIR/all"
  done
done
python3 - "$DIR/all" <<'PY'
import json, statistics, sys
rows = [l.split(" ", 1) for l in open(sys.argv[1])]
res = {}
for tag in ("A", "B"):
    js = [json.loads(r[1]) for r in rows if r[0] == tag]
    res[tag] = statistics.median(j["shapes_per_s"] for j in js)
    print(f"{tag}: {res[tag]:.2f} shapes/s median over {len(js)} runs "
          f"(step {statistics.median(j['step_s'] for j in js):.3f} s, "
          f"CPU {statistics.median(j['cpu_s_per_step'] for j in js):.3f} s/step, "
          f"last loss {js[-1]['loss']:.6f})")
print(f"B / A: {res['B'] / res['A']:.2f}x")
PY
