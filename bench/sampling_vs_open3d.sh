#!/usr/bin/env bash
# Side-by-side geometry-stage benchmark, partasm vs Open3D, in one run on the same meshes and
# the same cores (docs/benchmarks.md, "Geometry stages").
#
#   bench/sampling_vs_open3d.sh [BUILD_DIR] [CPUS]
#     BUILD_DIR  where sampling_bench was built (default build)
#     CPUS       taskset CPU list both tools are pinned to (default 0-1)
# Env: REPEAT (default 5).
set -euo pipefail
build=${1:-build}
cpus=${2:-0-1}
repeat=${REPEAT:-5}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

ncpu=$(taskset -c "$cpus" nproc)
"$build/bench/sampling_bench" --write-model "$work" >&2
echo "# $(date -u +%FT%TZ) $(uname -m), $(lscpu | sed -n 's/^Model name: *//p'), pinned to CPUs $cpus ($ncpu)"
for mode in outer all; do
  for threads in 1 "$ncpu"; do
    taskset -c "$cpus" "$build/bench/sampling_bench" "$work/chair_50k.glb" --mode "$mode" \
      --threads "$threads" --repeat "$repeat"
  done
done
# Open3D's calls are single-threaded here; OMP_NUM_THREADS gives it the same cores anyway.
OMP_NUM_THREADS=$ncpu taskset -c "$cpus" /usr/bin/python3 "$here/open3d_sampling.py" "$work" --repeat "$repeat"
