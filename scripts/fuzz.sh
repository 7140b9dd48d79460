#!/usr/bin/env bash
# The libFuzzer targets of tests/fuzz (glTF/GLB, OBJ, .sh3f, model.json + safetensors, HDF5
# shards, assembly reports, pickled .npy dicts): builds them with clang, ASan + UBSan into build-fuzz/ and runs them.
#
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]   fuzz each target for SECONDS (default 60; all
#                                                targets by default), new inputs kept in
#                                                build-fuzz/corpus/<target>
#   bash scripts/fuzz.sh --regress               every seed and regression input once
#   bash scripts/fuzz.sh --ci                    --regress, then a fixed-seed run of a fixed
#                                                number of inputs per target (make fuzz-test):
#                                                the same inputs on every machine, so CI is not
#                                                flaky, about 15 s a target
#
#   FUZZ_FORK=1 bash scripts/fuzz.sh ...         fork mode: fuzz on past crashes and hangs
#
# Seeds: tests/fuzz/corpus/<target>. A crash leaves its input in build-fuzz/crashes/<target>/ and
# ends the script non-zero: fix it, and keep the input in tests/fuzz/regressions/<target>/ so
# that --regress and --ci run it from then on. Inputs that break a Debian library itself are
# kept in tests/fuzz/upstream/ instead (README there). Long runs in the background:
# `nohup bash scripts/fuzz.sh 3600 gltf_fuzz &`.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
mode=run
seconds=60
case "${1:-}" in
  --regress) mode=regress; shift ;;
  --ci) mode=ci; shift ;;
esac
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

# Inputs per target of the --ci run (about 15 s each on one core of a 2-core CI machine; the
# targets run at very different speeds).
declare -A ci_runs=([gltf_fuzz]=12000 [obj_fuzz]=80 [sh3f_fuzz]=800 [model_file_fuzz]=150000
                    [report_fuzz]=100000 [shard_fuzz]=2000 [npy_dict_fuzz]=200000
                    [templates_fuzz]=50000)

status=0
run_target() {  # target, then libFuzzer arguments after the common ones
  local t="$1"; shift
  local exe="$out/tests/fuzz/$t"
  [[ -x "$exe" ]] || { echo "fuzz: no target $t" >&2; exit 1; }
  mkdir -p "$out/crashes/$t"
  "$exe" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$out/crashes/$t/" \
    "$@" 2>"$out/$t.log" || { status=1; tail -40 "$out/$t.log" >&2; }
}

for t in "${targets[@]}"; do
  seeds="$root/tests/fuzz/corpus/$t"
  regressions="$root/tests/fuzz/regressions/$t"
  inputs=("$seeds")
  [[ -d "$regressions" ]] && inputs+=("$regressions")
  case "$mode" in
    regress | ci)
      n=$(find "${inputs[@]}" -type f | wc -l)
      echo "fuzz: $t: $n seed and regression inputs once"
      run_target "$t" -runs=0 "${inputs[@]}"
      if [[ "$mode" == ci && "${ci_runs[$t]:-0}" -gt 0 ]]; then
        echo "fuzz: $t: ${ci_runs[$t]} inputs from seed 1"
        rm -rf "$out/ci-corpus/$t"; mkdir -p "$out/ci-corpus/$t"
        run_target "$t" -seed=1 -runs="${ci_runs[$t]}" "$out/ci-corpus/$t" "${inputs[@]}"
        grep -E "^Done" "$out/$t.log" || true
      fi
      ;;
    run)
      echo "fuzz: $t for ${seconds}s (corpus $out/corpus/$t, seeds $seeds)"
      mkdir -p "$out/corpus/$t"
      extra=()
      # Fork mode fuzzes on past a crash or hang in forked children (each still leaves its input in
      # crashes/ and fails the script): for a library that breaks often, as libhdf5 did on layout-1
      # shards (tests/fuzz/upstream/README.md). FUZZ_FORK=1 turns it on for any target.
      [[ "${FUZZ_FORK:-0}" == 1 ]] && extra=(-fork=1 -ignore_timeouts=1 -ignore_crashes=1)
      run_target "$t" "${extra[@]}" -max_total_time="$seconds" -print_final_stats=1 \
        "$out/corpus/$t" "${inputs[@]}"
      grep -E "^(Done|stat::number_of_executed_units|stat::peak_rss_mb)" "$out/$t.log" | sort -u || true
      echo "fuzz: $t: corpus now $(find "$out/corpus/$t" -type f | wc -l) inputs," \
        "$(find "$out/crashes/$t" -type f | wc -l) crash/timeout inputs in $out/crashes/$t"
      [[ -z "$(ls -A "$out/crashes/$t")" ]] || status=1
      ;;
  esac
done
exit "$status"
