#!/bin/sh
# The torch-free inference engine against libtorch, everything of docs/benchmarks.md
# "### Torch-free inference engine" in one run: start-up of both executables, network
# throughput (paper size and the bundled model), end-to-end assemble with and without a
# thumbnail.   Usage: bench/engine_bench.sh BUILD_DIR
set -eu
BUILD=${1:-build}
M=$(mktemp -d); trap 'rm -rf "$M"' EXIT
. "$(dirname "$0")/cpu_kernels.sh"
echo "== load: $(uptime)"
echo "== start-up (perf stat -r 20 ... --version)"
for exe in partasm-torch partasm; do
  printf '%-14s ' "$exe"; perf stat -r 20 "$BUILD/$exe" --version 2>&1 >/dev/null | awk '/task-clock/{c=$1} /elapsed/{e=$1} END {printf "elapsed %.1f ms, CPU %.1f ms\n", e*1000, c}'
done
echo "== network, paper size (6 layers, d_model 256, 8 heads, ff 512, noise 64), 20 parts x 1000 points"
"$BUILD/bench/inference_bench" --iters 5 --batch 8 --threads 2 --keep "$M/paper"
echo "-- same, with the kernels partasm's engine picks on this CPU (${ENGINE_ENV:-OpenBLAS default}; libtorch shares the library in this process)"
env $ENGINE_ENV "$BUILD/bench/inference_bench" --model "$M/paper" --iters 5 --batch 8 --threads 2 --parts 20
echo "== network, bundled model (4 layers, d_model 128, 256 points), 20 parts"
"$BUILD/bench/inference_bench" --model assets/models/network --iters 20 --batch 8 --threads 2
env $ENGINE_ENV "$BUILD/bench/inference_bench" --model assets/models/network --iters 20 --batch 8 --threads 2 --torch 0
echo "-- 10 noise samples per shape"
env $ENGINE_ENV "$BUILD/bench/inference_bench" --model assets/models/network --iters 10 --batch 8 --samples 10 --threads 2
echo "== load: $(uptime)"
echo "== assemble, bundled model, no thumbnail"
sh bench/engine_e2e.sh "$BUILD" 5
echo "== assemble, bundled model, 512 px thumbnail"
sh bench/engine_e2e.sh "$BUILD" 5 --thumbnail "$M/t.png"
echo "== assemble, paper-size model, no thumbnail"
sh bench/engine_e2e.sh "$BUILD" 3 --model "$M/paper"
echo "== load: $(uptime)"
