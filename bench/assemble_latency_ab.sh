#!/bin/sh
# Single-kit `partasm assemble` latency of two builds side by side, runs interleaved (A, B, A, B,
# ...) so that machine noise falls on both alike: wall time from process start (GNU time) and the
# report's `thumbnail` stage, medians of N runs after one warm-up each (docs/benchmarks.md
# "Single-kit latency").
#   Usage: bench/assemble_latency_ab.sh PARTASM_A PARTASM_B KIT [N] [extra assemble args...]
# e.g. bench/assemble_latency_ab.sh /tmp/old/partasm build/partasm kit.glb 7 --thumbnail /tmp/t.png
set -eu
A=$1; B=$2; KIT=$3; N=${4:-7}; shift 3; [ $# -gt 0 ] && shift
DIR=$(mktemp -d); trap 'rm -rf "$DIR"' EXIT
for exe in "$A" "$B"; do "$exe" -q assemble "$KIT" -o "$DIR/out.glb" "$@"; done  # warm-up
for i in $(seq "$N"); do
  for tag in A B; do
    exe=$A; [ "$tag" = B ] && exe=$B
    /usr/bin/time -f "%e" -o "$DIR/t" "$exe" -q assemble "$KIT" -o "$DIR/out.glb" --report "$DIR/r.json" "$@"
    python3 -c "import json; t=json.load(open('$DIR/r.json'))['timings_ms']; print('$tag', open('$DIR/t').read().split()[-1], t.get('thumbnail', 0))" >> "$DIR/all"
  done
done
python3 - "$DIR/all" "$N" <<'PY'
import sys, statistics
rows = [l.split() for l in open(sys.argv[1])]
for tag in ("A", "B"):
    wall = [float(r[1]) for r in rows if r[0] == tag]
    thumb = [float(r[2]) for r in rows if r[0] == tag]
    print(f"{tag}: wall median {statistics.median(wall):.3f} s (min {min(wall):.3f}, max {max(wall):.3f}); "
          f"thumbnail stage median {statistics.median(thumb):.0f} ms over {len(wall)} runs")
PY
