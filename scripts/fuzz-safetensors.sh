#!/usr/bin/env bash
# Builds tests/fuzz/safetensors_fuzz.cpp with clang's libFuzzer (+ ASan/UBSan) and runs it for
# N seconds (default 60) on tests/fuzz/corpus/safetensors, adding new interesting inputs there.
# Needs clang (Debian clang 14 ships libFuzzer). Usage: bash scripts/fuzz-safetensors.sh [seconds]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-60}"
out="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
mkdir -p "$out" "$root/tests/fuzz/corpus/safetensors"
clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$root" "$root/tests/fuzz/safetensors_fuzz.cpp" "$root/io/safetensors.cpp" "$root/io/error.cpp" \
  "$root/io/atomic_file.cpp" "$root/model/model_config.cpp" -lfmt -o "$out/safetensors_fuzz"
"$out/safetensors_fuzz" -max_total_time="$seconds" -max_len=4096 -timeout=5 -rss_limit_mb=1024 \
  "$root/tests/fuzz/corpus/safetensors"
