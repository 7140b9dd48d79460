#!/usr/bin/env bash
# Every program `make bench` runs, on an emulated CPU with AVX2 and no AVX-512, at small sizes:
# each must exit 0 and none may die of an illegal instruction (docs/benchmarks.md, "On a CPU
# without AVX-512"). For machines whose own CPU has AVX-512, where a kernel chosen wrongly would
# go unnoticed.
#
#   bench/avx2_emulated.sh [BUILD_DIR] [OUT_DIR]
#
# How: QEMU's user-mode emulator (Debian qemu-user) runs each program with the CPU model
# EPYC-Milan (AMD Zen 3: AVX2, FMA, no AVX-512): CPUID reports that CPU, so
# __builtin_cpu_supports, OpenBLAS's and libtorch's own detection and Mesa's LLVM all see it,
# and any AVX-512 instruction raises SIGILL (QEMU 7.2 implements AVX2, not AVX-512; the script
# first proves this with a probe it compiles). /proc/cpuinfo is the host's under QEMU, so the
# shell side of the benchmarks (bench/cpu_kernels.sh, the only place a script picks kernels) is
# shown the host's /proc/cpuinfo with every avx512 flag removed (PARTASM_CPUINFO). OPENBLAS_CORETYPE is unset:
# detection, not a preset, is what is checked. Emulation is about 100x slower than the CPU:
# sizes are the smallest that still run each code path (every program takes 2-60 s).
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(realpath "${1:-$root/build}")"
out="${2:-$root/work/avx2-emulated}"
cpu_model=EPYC-Milan
command -v qemu-x86_64 >/dev/null ||
  { echo "avx2-emulated: qemu-x86_64 not found (apt-get install qemu-user)" >&2; exit 1; }
[[ -x "$build/partasm" && -x "$build/bench/inference_bench" ]] ||
  { echo "avx2-emulated: $build is not built (make build)" >&2; exit 1; }
rm -rf "$out"; mkdir -p "$out"
unset OPENBLAS_CORETYPE
export OMP_NUM_THREADS=2
emu() { qemu-x86_64 -cpu "$cpu_model" "$@" 2> >(grep -v "TCG doesn't support requested feature" >&2); }

# 0. The probe: the emulated CPU reports AVX2 and not AVX-512, runs AVX2 + FMA, traps AVX-512.
cat > "$out/probe.c" <<'C'
#include <immintrin.h>
#include <stdio.h>
__attribute__((target("avx2,fma"))) static float f256(float x) {
    __m256 a = _mm256_set1_ps(x); a = _mm256_fmadd_ps(a, a, a); float o[8]; _mm256_storeu_ps(o, a); return o[0]; }
__attribute__((target("avx512f"))) static float f512(float x) {
    return _mm512_reduce_add_ps(_mm512_set1_ps(x)); }
int main(int argc, char** argv) {
    (void)argv;
    printf("cpu_supports avx2=%d fma=%d avx512f=%d\n", !!__builtin_cpu_supports("avx2"),
           !!__builtin_cpu_supports("fma"), !!__builtin_cpu_supports("avx512f"));
    printf("avx2+fma ran: %g\n", f256((float)argc));
    fflush(stdout);
    printf("avx512 ran: %g\n", f512((float)argc));
    return 0;
}
C
cc -O2 "$out/probe.c" -o "$out/probe" || exit 1
probe=$(emu "$out/probe" 2>&1); probe_rc=$?
echo "$probe" | sed 's/^/probe: /'
if [[ $probe_rc -eq 0 ]] || grep -q "avx512 ran" <<< "$probe" ||
   ! grep -q "avx2=1 fma=1 avx512f=0" <<< "$probe" || ! grep -q "avx2+fma ran" <<< "$probe"; then
  echo "avx2-emulated: the emulator does not model an AVX2-only CPU here (rc $probe_rc): nothing checked" >&2
  exit 1
fi

# 1. The shell side: cpu_kernels.sh picks no AVX-512 kernel when /proc/cpuinfo has none.
sed 's/ avx512[a-z0-9_]*//g' /proc/cpuinfo > "$out/cpuinfo"
PARTASM_CPUINFO="$out/cpuinfo" bash -c ". '$root/bench/cpu_kernels.sh' && echo \"ENGINE_ENV=\$ENGINE_ENV\"" \
  > "$out/cpu_kernels.txt" 2>&1
cat "$out/cpu_kernels.txt"
shell_ok=1
grep -q "avx512" "$out/cpu_kernels.txt" && shell_ok=0
grep -q "^ENGINE_ENV=$" "$out/cpu_kernels.txt" || shell_ok=0

# 2. The programs, one small run of each make-bench job's binaries under the emulated CPU.
w="$out/work"; mkdir -p "$w"
"$build/bench/sampling_bench" --write-model "$w" > /dev/null
"$build/bench/assemble_bench" --write-kit "$w" > /dev/null
"$build/partasm" -q synth --category chair --count 8 --seed 1 --out-dir "$w/synth" > /dev/null
glb=$(ls "$w"/synth/*.glb | head -n 1)
jobs=(
  "synth|$build/bench/synth_bench --count 2 --threads 2 --repeat 1"
  "preprocess|$build/partasm -q preprocess $w/synth --out-dir $w/data --points 256"
  "sampling|$build/bench/sampling_bench $w/chair_50k.glb --threads 2 --repeat 1"
  "sampling-open3d-side|/usr/bin/python3 $root/bench/open3d_sampling.py $w --repeat 1"
  "render|$build/partasm -q render $glb -o $w/render.png --size 128"
  "blender-side|/usr/bin/blender -b --factory-startup --python $root/bench/blender_render.py -- thumb $glb $w/blender.png 64"
  "render-bench|$build/bench/render_bench --benchmark_filter=BM_Thumbnail512/outline:0 --benchmark_min_time=0"
  "assemble|$build/partasm -q assemble $w/kit20.glb -o $w/kit20-out.glb --thumbnail $w/kit20.png --thumbnail-size 128"
  "assemble-bench|$build/bench/assemble_bench --benchmark_filter=BM_AssembleKit20/samples:1/thumbnail:0/refine:1 --benchmark_min_time=0"
  "engine-and-libtorch|$build/bench/inference_bench --iters 1 --batch 1 --threads 2 --parts 4 --keep $w/paper --dump $w/paper-in"
  "pytorch-side|/usr/bin/python3 $root/bench/inference_pytorch.py --model $w/paper --inputs $w/paper-in --threads 2 --iters 1"
  "train-step|$build/bench/train_bench --threads 2 --batch 2 --parts 4 --points 64 --layers 1 --d-model 32 --samples 2 --steps 1 --warmup 0"
  "train|$build/partasm-torch -q train --data $w/data --out-dir $w/run --epochs 1 --batch-size 2 --layers 1 --d-model 32 --heads 2 --ff-dim 32 --points 64 --samples 2 --match-points 16 --val-shapes 1 --progress none"
)
status=0
printf '| program | exit | seconds |\n|---|---:|---:|\n' > "$out/table.md"
for job in "${jobs[@]}"; do
  IFS='|' read -r name cmd <<< "$job"
  case "$name" in
    sampling-open3d-side) /usr/bin/python3 -c 'import open3d' 2>/dev/null || { echo "$name: skipped (no open3d)"; continue; } ;;
    blender-side) command -v blender > /dev/null || { echo "$name: skipped (no blender)"; continue; } ;;
    pytorch-side) /usr/bin/python3 -c 'import torch' 2>/dev/null || { echo "$name: skipped (no python3-torch)"; continue; } ;;
  esac
  start=$(date +%s)
  # shellcheck disable=SC2086
  emu $cmd > "$out/$name.txt" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  grep -q "Illegal instruction\|signal 4" "$out/$name.txt" && rc=132
  printf '| %s | %d | %d |\n' "$name" "$rc" "$secs" >> "$out/table.md"
  echo "$name: exit $rc ($secs s)"
  [[ $rc -eq 0 ]] || { status=1; tail -n 5 "$out/$name.txt" >&2; }
done
kernels=$(grep -o '"openblas_kernels":"[^"]*"' "$out/engine-and-libtorch.txt" 2>/dev/null | head -n 1 | cut -d'"' -f4)
echo "OpenBLAS kernels the engine got on the emulated CPU: ${kernels:-?}" | tee -a "$out/table.md"
[[ "$kernels" == SkylakeX* || "$kernels" == Cooperlake* || "$kernels" == SapphireRapids* ]] && status=1
[[ "$shell_ok" == 0 ]] && status=1
echo "cpu_kernels.sh on the AVX2-only /proc/cpuinfo: $([[ $shell_ok == 1 ]] && echo ok || echo FAILED)" | tee -a "$out/table.md"
echo "avx2-emulated: $([[ $status -eq 0 ]] && echo "every program ran" || echo FAILED) ($out/table.md)" >&2
exit $status
