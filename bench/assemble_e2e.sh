#!/bin/sh
# End-to-end `partasm assemble` of the 20-part bench kit, as a user runs it: wall time from
# process start and peak resident memory (GNU time), median of N runs (docs/benchmarks.md
# "## Assembly").   Usage: bench/assemble_e2e.sh BUILD_DIR [N] [extra assemble args...]
set -eu
BUILD=${1:-build}; N=${2:-5}; shift 2 2>/dev/null || shift $#
DIR=$(mktemp -d); trap 'rm -rf "$DIR"' EXIT
"$BUILD/bench/assemble_bench" --write-kit "$DIR"
for i in $(seq "$N"); do
  /usr/bin/time -f "%e %M" -o "$DIR/time.$i" "$BUILD/partasm" -q assemble "$DIR/kit20.glb" \
      --poses "$DIR/kit20.poses.json" -o "$DIR/out.glb" --report "$DIR/report.json" "$@"
done
cat "$DIR"/time.* | sort -n | awk -v n="$N" '{t[NR]=$1; if ($2 > m) m=$2} END {
  printf "wall_s median %.3f (min %.3f, max %.3f); peak RSS max %.1f MB over %d runs\n",
         t[int((n+1)/2)], t[1], t[n], m/1024, n }'
python3 -c "import json,sys; print('timings_ms', json.load(open('$DIR/report.json'))['timings_ms'])"
