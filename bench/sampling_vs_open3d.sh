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
      --threads "$threads" --repeat "$repeat" | tee -a "$work/results.jsonl"
  done
done
# Open3D's calls are single-threaded here; OMP_NUM_THREADS gives it the same cores anyway.
OMP_NUM_THREADS=$ncpu taskset -c "$cpus" /usr/bin/python3 "$here/open3d_sampling.py" "$work" \
  --repeat "$repeat" | tee -a "$work/results.jsonl"

/usr/bin/python3 - "$work/results.jsonl" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
o3d = next(r for r in rows if r["tool"].startswith("open3d"))
print(f"\n{'run (medians, seconds)':34} {'wall':>7} {'CPU':>7} {'BVH':>7} {'lines':>7} {'FPS':>7} {'frames':>7}"
      f" {'vs Open3D wall':>15} {'CPU':>6}")
for r in rows:
    if r is o3d:
        name, stages = o3d["tool"], (float("nan"), r["sum_sample_points_uniformly_s"], r["sum_fps_s"],
                                     r["sum_oriented_bounding_box_s"])
    else:
        name = f"partasm {r['mode']}, {r['threads']} thread(s)"
        stages = (r["sum_bvh_build_s"], r["sum_rays_s"], r["sum_fps_s"], r["wall_frames_s"])
    w, c = r["wall_end_to_end_s"], r["cpu_end_to_end_s"]
    print(f"{name:34} {w:7.3f} {c:7.3f} " + " ".join(f"{x:7.3f}" for x in stages) +
          f" {o3d['wall_end_to_end_s'] / w:14.1f}x {o3d['cpu_end_to_end_s'] / c:5.1f}x")
PY
