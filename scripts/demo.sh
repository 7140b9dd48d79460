#!/usr/bin/env bash
# The main job on the bundled sample (make demo): describe it, convert it, validate the result.
# Usage: scripts/demo.sh PATH/TO/partasm OUTDIR
set -euo pipefail
exe="${1:?usage: demo.sh PATH/TO/partasm OUTDIR}"
out="${2:-out}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sample="$root/assets/samples/chair.glb"
mkdir -p "$out"

echo "== partasm info $sample"
"$exe" info "$sample"
echo
echo "== partasm convert -> $out/chair.glb, $out/chair.obj"
"$exe" convert "$sample" "$out/chair.glb"
"$exe" convert "$sample" "$out/chair.obj"
echo
echo "== Khronos glTF validator on $out/chair.glb"
node "$root/tools/validate-gltf.js" "$out/chair.glb"
