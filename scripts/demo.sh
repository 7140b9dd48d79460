#!/usr/bin/env bash
# make demo: the main job on the bundled samples. Each sample (a chair, a table, a lamp; see
# assets/README.md) is scrambled into a kit of loose parts, then assembled by the bundled default
# model; results, thumbnails and a before/after contact sheet go to OUTDIR.
# Usage: scripts/demo.sh PATH/TO/partasm OUTDIR
set -euo pipefail
exe="${1:?usage: demo.sh PATH/TO/partasm OUTDIR}"
out="${2:-out}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mkdir -p "$out"

sheet=()
summary=()
for kit in chair table lamp; do
  sample="$root/assets/samples/$kit.glb"
  "$exe" -q scramble "$sample" -o "$out/$kit-kit.glb" --seed 7 --report "$out/$kit-truth.json"
  start=$(date +%s%N)
  "$exe" -q assemble "$out/$kit-kit.glb" -o "$out/$kit.glb" --thumbnail "$out/$kit.png" \
    --report "$out/$kit.json" --seed 7
  ms=$(( ($(date +%s%N) - start) / 1000000 ))
  node "$root/tools/validate-gltf.js" "$out/$kit.glb" >/dev/null
  parts=$(python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["parts"]))' "$out/$kit.json")
  summary+=("$(printf '%-6s %2s parts  kit %-22s -> %-16s %5d ms (process start to file)  thumbnail %s' \
    "$kit" "$parts" "$out/$kit-kit.glb" "$out/$kit.glb" "$ms" "$out/$kit.png")")
  sheet+=("$out/$kit-kit.glb" "$out/$kit.glb")
done
"$exe" -q render "${sheet[@]}" -o "$out/before-after.png" --columns 2 --size 320
printf '%s\n' "${summary[@]}"
echo "before/after contact sheet (kit | assembled, one row per sample): $out/before-after.png"
