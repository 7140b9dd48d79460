#!/usr/bin/env bash
# cmake --install the build into a temporary prefix, build tests/install/consumer against it
# with find_package(partasm) (all components, then COMPONENTS io), and run it on the bundled
# sample.
set -euo pipefail
build="${1:?usage: run.sh BUILD_DIR SOURCE_DIR}"
src="${2:?usage: run.sh BUILD_DIR SOURCE_DIR}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
test -x "$tmp/prefix/bin/partasm"
test -x "$tmp/prefix/bin/partasm-torch"
# partasm forwards train/eval to the partasm-torch installed beside it.
"$tmp/prefix/bin/partasm" train --help | grep -- "--data" >/dev/null  # not -q: an early exit would SIGPIPE partasm (pipefail)
test -f "$tmp/prefix/include/partasm/io/scene.h"
gen=""; command -v ninja >/dev/null && gen="-G Ninja"
# Every component (the default), then io alone: it must configure, build and run without the
# other components' dependencies being looked up (tests/install/consumer/CMakeLists.txt).
for components in "" "io"; do
  rm -rf "$tmp/build"
  cmake -S "$src/tests/install/consumer" -B "$tmp/build" $gen -DCMAKE_PREFIX_PATH="$tmp/prefix" \
    -DPARTASM_COMPONENTS="$components" >/dev/null
  cmake --build "$tmp/build" >/dev/null
  out="$("$tmp/build/consumer" "$src/assets/samples/chair.glb")"
  echo "components '${components:-all}': $out"
  [[ "$out" == *"4 parts"* ]]
  if [[ -z "$components" ]]; then  # every component: a consumer of the libtorch layer links and runs
    [[ "$("$tmp/build/consumer_train" "$src/assets/samples/chair.glb")" == *"4 parts"* ]]
  fi
done
# An unknown component is refused.
if cmake -S "$src/tests/install/consumer" -B "$tmp/bad" $gen -DCMAKE_PREFIX_PATH="$tmp/prefix" \
     -DPARTASM_COMPONENTS="bogus" >/dev/null 2>&1; then
  echo "find_package(partasm COMPONENTS bogus) succeeded" >&2
  exit 1
fi
