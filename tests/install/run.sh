#!/usr/bin/env bash
# cmake --install the build into a temporary prefix, build tests/install/consumer against it
# with find_package(partasm), and run it on the bundled sample.
set -euo pipefail
build="${1:?usage: run.sh BUILD_DIR SOURCE_DIR}"
src="${2:?usage: run.sh BUILD_DIR SOURCE_DIR}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
test -x "$tmp/prefix/bin/partasm"
test -x "$tmp/prefix/bin/partasm-torch"
# partasm forwards train/eval to the partasm-torch installed beside it.
"$tmp/prefix/bin/partasm" train --help | grep -q -- "--data"
test -f "$tmp/prefix/include/partasm/io/scene.h"
gen=""; command -v ninja >/dev/null && gen="-G Ninja"
cmake -S "$src/tests/install/consumer" -B "$tmp/build" $gen -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/build" >/dev/null
out="$("$tmp/build/consumer" "$src/assets/samples/chair.glb")"
echo "$out"
[[ "$out" == *"4 parts"* ]]
