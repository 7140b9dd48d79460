#!/bin/sh
# partasm's inference engine against the same model run in Python PyTorch eager (Debian
# python3-torch through /usr/bin/python3), same model file, same inputs, same threads, in one run
# (docs/benchmarks.md "### Against Python PyTorch eager"). Each side runs twice, interleaved, so
# that a change of machine load shows up as a spread instead of a bias.
# Usage: bench/inference_vs_pytorch.sh BUILD_DIR [ITERS]
set -eu
BUILD=${1:-build}
ITERS=${2:-10}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
M=$(mktemp -d); trap 'rm -rf "$M"' EXIT
PY=/usr/bin/python3
export OMP_NUM_THREADS=2 OMP_WAIT_POLICY=PASSIVE
. "$ROOT/bench/cpu_kernels.sh"
echo "== load: $(uptime)"
# Paper size (random weights: timing does not depend on them), then the bundled model.
"$BUILD/bench/inference_bench" --torch 0 --iters 1 --batch 8 --threads 2 --peak 0 --keep "$M/paper" --dump "$M/paper-in" >/dev/null
"$BUILD/bench/inference_bench" --torch 0 --iters 1 --batch 8 --threads 2 --peak 0 --model "$ROOT/assets/models/network" --dump "$M/default-in" >/dev/null
{
for round in 1 2; do
  for m in paper default; do
    dir="$M/paper"; [ "$m" = default ] && dir="$ROOT/assets/models/network"
    echo "== round $round, model $m"
    # partasm's engine picks OpenBLAS's kernels from the CPU's flags (model/engine/blas.h); the bench
    # binary links libtorch too, which loads OpenBLAS first, so the same choice is passed here.
    env $ENGINE_ENV "$BUILD/bench/inference_bench" --torch 0 --model "$dir" --iters "$ITERS" --batch 8 --threads 2
    py() { $PY "$ROOT/bench/inference_pytorch.py" --model "$dir" --inputs "$M/$m-in" --threads 2 --iters "$ITERS" "$@"; }
    pyk() { env $ENGINE_ENV $PY "$ROOT/bench/inference_pytorch.py" --model "$dir" --inputs "$M/$m-in" --threads 2 --iters "$ITERS" "$@"; }
    # Python as it starts (OpenBLAS's own detection; glibc's default heap) ...
    py | sed 's/"impl": "pytorch-eager"/"impl": "pytorch-eager-default"/'
    # ... with the engine's kernels (the same as the default where the engine picks none) ...
    pyk | sed 's/"impl": "pytorch-eager"/"impl": "pytorch-eager-engine-kernels"/'
    # ... and with the heap settings partasm's network commands use (cli/main.cpp mallopt:
    # freed blocks are kept instead of unmapped, so big activations do not page-fault each call),
    # in both encoder layouts: the strongest Python baseline we found.
    H="glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=2147483647"
    GLIBC_TUNABLES=$H pyk | sed 's/"impl": "pytorch-eager"/"impl": "pytorch-eager-engine-kernels-heap"/'
    GLIBC_TUNABLES=$H pyk --batch-first 0 | sed 's/"impl": "pytorch-eager"/"impl": "pytorch-eager-engine-kernels-heap-seqfirst"/'
  done
done
} | tee "$M/log"
echo "== summary: shapes/s, best of the two rounds; engine / each Python variant; % of the GEMM peak"
$PY - "$M/log" <<'PY'
import collections, json, sys
best = collections.defaultdict(float)
gflop, peaks = {}, []
for line in open(sys.argv[1]):
    if line.startswith('{"gemm_peak"'):
        peaks.append(json.loads(line)["gemm_peak"]["gflops"])
    elif line.startswith("{") and "shapes_per_s" in line:
        j = json.loads(line)
        key = ("paper" if j["d_model"] == 256 else "bundled", j["batch"], j["impl"])
        best[key] = max(best[key], j["shapes_per_s"])
        if "gemm_gflop_per_shape" in j:
            gflop[key[0]] = j["gemm_gflop_per_shape"]
peak = max(peaks) if peaks else 0
if peak:
    print(f"GEMM peak (the engine's OpenBLAS, 2 threads, best of {len(peaks)} measurements): {peak:.1f} GFLOP/s")
def pct(model, v):
    return f"{100 * v * gflop[model] / peak:5.1f} %" if peak and model in gflop else "  -"
for (model, batch, impl), v in sorted(best.items()):
    if impl != "engine":
        e = best[(model, batch, "engine")]
        print(f"{model:8s} batch {batch}: engine {e:6.1f} ({pct(model, e)})  {impl:40s} {v:6.1f} ({pct(model, v)})  ratio {e / v:5.1f}x")
for model, g in sorted(gflop.items()):
    if peak:
        print(f"{model:8s}: {g:.3f} GFLOP per shape in GEMMs: at most {peak / g:.1f} shapes/s at the peak")
PY
echo "== load: $(uptime)"
