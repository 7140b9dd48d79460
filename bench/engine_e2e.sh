#!/bin/sh
# End-to-end `partasm assemble` of the 20-part bench kit WITH the network, side by side:
# partasm-torch (libtorch provider, the old path) and partasm (torch-free engine), same kit,
# same model, same arguments, interleaved runs. Wall time from process start and peak RSS by GNU
# time, median of N runs, plus the last run's timings_ms (docs/benchmarks.md "### Torch-free
# inference engine").
#   Usage: bench/engine_e2e.sh BUILD_DIR [N] [extra assemble args: --model DIR, --thumbnail t.png, ...]
# Without --model the bundled default model is used.
set -eu
BUILD=${1:-build}; N=${2:-5}; shift 2 2>/dev/null || shift $#
DIR=$(mktemp -d); trap 'rm -rf "$DIR"' EXIT
"$BUILD/bench/assemble_bench" --write-kit "$DIR" >/dev/null
for i in $(seq "$N"); do
  for exe in partasm-torch partasm; do
    /usr/bin/time -f "%e %M" -o "$DIR/time.$exe.$i" "$BUILD/$exe" -q assemble "$DIR/kit20.glb" \
        -o "$DIR/out.$exe.glb" --report "$DIR/report.$exe.json" "$@"
  done
done
for exe in partasm-torch partasm; do
  cat "$DIR"/time.$exe.* | sort -n | awk -v n="$N" -v exe="$exe" '{t[NR]=$1; if ($2 > m) m=$2} END {
    printf "%-14s wall_s median %.3f (min %.3f, max %.3f); peak RSS max %.1f MB over %d runs\n",
           exe, t[int((n+1)/2)], t[1], t[n], m/1024, n }'
  python3 -c "import json; r=json.load(open('$DIR/report.$exe.json')); print('   timings_ms', {k: round(v, 1) for k, v in r['timings_ms'].items()})"
done
"$BUILD/partasm" diff "$DIR/report.partasm-torch.json" "$DIR/report.partasm.json" >/dev/null 2>&1 \
  && echo "reports: partasm diff says equal" || echo "reports: partasm diff reports differences"
