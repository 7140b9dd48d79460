#!/usr/bin/env bash
# The libFuzzer targets of tests/fuzz (glTF/GLB, OBJ, .sh3f, model.json + safetensors, HDF5
# shards, assembly reports): builds them with clang, ASan + UBSan into build-fuzz/ and runs them.
#
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]   fuzz each target for SECONDS (default 60; all
#                                                targets by default), new inputs kept in
#                                                build-fuzz/corpus/<target>
#   bash scripts/fuzz.sh --regress               every seed and regression input once (CI)
#
# Seeds: tests/fuzz/corpus/<target>. A crash leaves its input in build-fuzz/crashes/<target>/ and
# ends the script non-zero: fix it, and keep the input in tests/fuzz/regressions/<target>/ so
# that `--regress` (make fuzz-test, CI) runs it from then on. Long runs: SECONDS=3600 in the
# background (`nohup bash scripts/fuzz.sh 3600 gltf_fuzz &`).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
mode=run
seconds=60
if [[ "${1:-}" == "--regress" ]]; then mode=regress; shift; fi
if [[ "${1:-}" =~ ^[0-9]+$ ]]; then seconds="$1"; shift; fi

gen=()
command -v ninja >/dev/null && gen=(-G Ninja)
CC=clang CXX=clang++ cmake -S "$root" -B "$out" "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPARTASM_FUZZ=ON -DPARTASM_BUILD_TESTS=OFF -DPARTASM_BUILD_BENCH=OFF >/dev/null
cmake --build "$out" -j "$(nproc)"

targets=("$@")
if ((${#targets[@]} == 0)); then
  for f in "$root"/tests/fuzz/*_fuzz.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/tests/fuzz/lsan.supp}"
status=0
for t in "${targets[@]}"; do
  exe="$out/tests/fuzz/$t"
  [[ -x "$exe" ]] || { echo "fuzz: no target $t" >&2; exit 1; }
  seeds="$root/tests/fuzz/corpus/$t"
  regressions="$root/tests/fuzz/regressions/$t"
  mkdir -p "$seeds" "$regressions" "$out/corpus/$t" "$out/crashes/$t"
  common=(-timeout=10 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$out/crashes/$t/")
  if [[ "$mode" == regress ]]; then
    n=$(find "$seeds" "$regressions" -type f | wc -l)
    echo "fuzz: $t: $n seed and regression inputs once"
    "$exe" "${common[@]}" -runs=0 "$seeds" "$regressions" 2>"$out/$t.log" || {
      status=1; tail -40 "$out/$t.log" >&2; }
  else
    echo "fuzz: $t for ${seconds}s (corpus $out/corpus/$t, seeds $seeds)"
    "$exe" "${common[@]}" -max_total_time="$seconds" -print_final_stats=1 \
      "$out/corpus/$t" "$seeds" "$regressions" 2>"$out/$t.log" || {
      status=1; tail -40 "$out/$t.log" >&2; }
    grep -E "^(Done|stat::number_of_executed_units|stat::peak_rss_mb)" "$out/$t.log" || true
    echo "fuzz: $t: corpus now $(find "$out/corpus/$t" -type f | wc -l) inputs"
  fi
done
exit "$status"
