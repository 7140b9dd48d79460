#!/usr/bin/env bash
# Side-by-side renderer benchmark, partasm vs Blender headless (Workbench), in one run on the
# same files and the same cores (docs/benchmarks.md, "Renderer").
#
#   bench/render_vs_blender.sh [BUILD_DIR] [CPUS]
#     BUILD_DIR  where partasm and render_bench were built (default build)
#     CPUS       taskset CPU list both tools are pinned to (default 0-1)
# Env: REPEAT (runs of each thumbnail command, median reported; default 3), SHEET_REPEAT
# (default 1), KEEP=DIR keeps the images there.
#
# Jobs: (1) a 512x512 3/4-view thumbnail of a 20-part, 49,920-triangle chair (GLB); (2) a
# contact sheet of 100 chairs (GLB files of 5,568 triangles each), 128x128 per model.
# Blender renders each of the 100 views to its own PNG (it has no contact-sheet compositor);
# partasm also composes the sheet with captions. Figures are whole-process wall-clock and CPU
# (user + system, all threads) medians, plus the in-process times both tools report.
set -euo pipefail
build=${1:-build}
cpus=${2:-0-1}
repeat=${REPEAT:-3}
sheet_repeat=${SHEET_REPEAT:-1}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pin=(taskset -c "$cpus")
blender=(blender -b --factory-startup)
partasm=$build/cli/partasm
[[ -x $partasm ]] || partasm=$build/partasm

"$build/bench/render_bench" --write-models "$work" >&2

# measure N CMD...: runs CMD N times (output to $work/last.log); prints the median wall-clock
# seconds and the median CPU seconds (user + system, all threads and child processes).
measure() {
  local n=$1; shift
  : >"$work/times.txt"
  for ((k = 0; k < n; ++k)); do
    /usr/bin/time -f '%e %U %S' -o "$work/time.txt" "$@" >"$work/last.log" 2>&1 ||
      { cat "$work/last.log" >&2; return 1; }
    cat "$work/time.txt" >>"$work/times.txt"
  done
  local median='{a[NR]=$1} END {printf "%.3f", (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'
  echo "$(awk '{print $1}' "$work/times.txt" | sort -g | awk "$median")" \
       "$(awk '{print $2+$3}' "$work/times.txt" | sort -g | awk "$median")"
}

echo "# $(date -u +%FT%TZ) $(uname -m), $(lscpu | sed -n 's/^Model name: *//p'), pinned to CPUs $cpus ($(${pin[@]} nproc))"
echo "# partasm: $("$partasm" --version 2>/dev/null | head -1); $(blender -b --version 2>/dev/null | head -1)"

m=$(measure "$repeat" "${pin[@]}" "$partasm" render "$work/chair_50k.glb" -o "$work/partasm_thumb.png")
read -r p_thumb p_thumb_cpu <<<"$m"
m=$(measure "$repeat" "${pin[@]}" "${blender[@]}" --python "$here/blender_render.py" -- thumb "$work/chair_50k.glb" "$work/blender_thumb.png" 512)
read -r b_thumb b_thumb_cpu <<<"$m"
b_thumb_json=$(grep '^BENCH_JSON' "$work/last.log" | cut -d' ' -f2-)
m=$(measure "$repeat" "${pin[@]}" "${blender[@]}" --python-expr "pass")
read -r b_start b_start_cpu <<<"$m"
m=$(measure "$sheet_repeat" "${pin[@]}" "$partasm" render "$work"/sheet/*.glb --size 128 -o "$work/partasm_sheet.png")
read -r p_sheet p_sheet_cpu <<<"$m"
m=$(measure "$sheet_repeat" "${pin[@]}" "${blender[@]}" --python "$here/blender_render.py" -- sheet "$work/sheet" "$work/blender_sheet" 128)
read -r b_sheet b_sheet_cpu <<<"$m"
b_sheet_json=$(grep '^BENCH_JSON' "$work/last.log" | cut -d' ' -f2-)

ratio() { echo "$2 / $1" | bc -l; }
printf '%-42s %9s %9s %7s %9s %9s %7s\n' "job (whole process, medians)" "partasm" "blender" "ratio" "partasm" "blender" "ratio"
printf '%-42s %9s %9s %7s %9s %9s %7s\n' "" "wall s" "wall s" "" "CPU s" "CPU s" ""
printf '%-42s %9.3f %9.3f %6.1fx %9.3f %9.3f %6.1fx\n' "thumbnail 512x512, 20 parts, 49,920 tris" \
  "$p_thumb" "$b_thumb" "$(ratio "$p_thumb" "$b_thumb")" "$p_thumb_cpu" "$b_thumb_cpu" "$(ratio "$p_thumb_cpu" "$b_thumb_cpu")"
printf '%-42s %9.3f %9.3f %6.1fx %9.3f %9.3f %6.1fx\n' "contact sheet, 100 models, 128x128 each" \
  "$p_sheet" "$b_sheet" "$(ratio "$p_sheet" "$b_sheet")" "$p_sheet_cpu" "$b_sheet_cpu" "$(ratio "$p_sheet_cpu" "$b_sheet_cpu")"
printf '%-42s %9s %9.3f %7s %9s %9.3f\n' "blender start-up alone (--python-expr pass)" "-" "$b_start" "" "-" "$b_start_cpu"
echo "blender in-process, thumbnail: $b_thumb_json"
echo "blender in-process, sheet:     $b_sheet_json"
echo "# partasm in-process (render_bench, Google Benchmark):"
"${pin[@]}" "$build/bench/render_bench" --benchmark_min_time=1 2>/dev/null | grep -E '^BM_|^Run on|^Benchmark'
if [[ -n "${KEEP:-}" ]]; then
  mkdir -p "$KEEP"
  cp "$work"/partasm_thumb.png "$work"/blender_thumb.png "$work"/partasm_sheet.png "$KEEP"/
  cp "$work"/blender_sheet/chair_000.png "$KEEP"/blender_sheet_chair_000.png
fi
