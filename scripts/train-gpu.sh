#!/usr/bin/env bash
# make model-gpu: the bundled model's training (scripts/make-model.sh: synth -> preprocess ->
# stage 1 -> fine-tuning on synth + the real corpus -> the in-process decoder) on a GPU machine,
# in one command. It builds partasm there against that machine's CUDA libtorch, makes the data
# there, trains on the GPU, and leaves in OUT only what is worth bringing back: the weights, the
# training logs and the run folders' checkpoints (no data sets).
#
#   scripts/train-gpu.sh [OUT]          OUT default work/gpu-out
#
# Environment (defaults in brackets); every variable of scripts/make-model.sh passes through
# (CONFIG, STAGE1_INIT, SYNTH_COUNT, FINETUNE, CORPUS_REPEAT, INPROCESS_EPOCHS, ...):
#   TORCH_DIR   folder holding TorchConfig.cmake of a CUDA build of libtorch (pytorch.org's
#               libtorch: libtorch/share/cmake/Torch) [python3's torch, when it was built with
#               CUDA: torch.utils.cmake_prefix_path/Torch]
#   DEVICE      cuda, or cpu: Debian's libtorch and the CPU, for trying the command end to end
#               on any machine (tests/cli/train_gpu_script_test.cpp runs it so) [cuda]
#   BUILD       build folder made and built here (partasm, partasm-torch) [build-gpu]
#   PARTASM_BIN a folder with partasm and partasm-torch already built: no build [empty]
#   WORK        synth data, preprocessed data and run folders [work/gpu]
#   CORPUS      the real corpus preprocessed elsewhere (`partasm preprocess
#               /usr/share/sweethome3d/furniture --seed 7 --max-parts 20`, 20 MB), for a GPU
#               machine without Debian's sweethome3d-furniture [empty: preprocessed here]
#   MINUTES     time budget for training, counted from the start of this command: the running
#               leg stops with a checkpoint when it is spent [0: none]
#   RESUME      an earlier OUT: its run folders are unpacked into WORK first, so the runs
#               continue where they stopped (on another machine too) [empty]
#
# OUT afterwards: status.txt (finished or stopped, the device, the times), run.tar,
# run-mix.tar, run-inprocess.tar (each run folder without data: checkpoint, metrics.jsonl,
# train_config.json, model.json; the weights are in the checkpoint), and when the recipe finished, model.json +
# model.safetensors (the model to copy into assets/models/network) and logs.tar (metrics.jsonl,
# metrics-finetune.jsonl, metrics-inprocess.jsonl: the logs for assets/training-logs/default).
# 7 files, each under 16 MiB with the default configs (the largest, run-inprocess.tar, 15.4 MB:
# what a lent machine's $OUT brings back).
# Exit status: 0 finished; 75 stopped by MINUTES (run again with RESUME=OUT); 2 no CUDA
# libtorch or no GPU; other: the failing step's.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/work/gpu-out}"
device="${DEVICE:-cuda}"
work="${WORK:-$root/work/gpu}"
build="${BUILD:-$root/build-gpu}"
minutes="${MINUTES:-0}"
started=$(date +%s)
fail() { echo "train-gpu: $*" >&2; exit 2; }
[[ "$device" == cuda || "$device" == cpu ]] || fail "DEVICE=$device: expected cuda or cpu"
awk -v m="$minutes" 'BEGIN { exit !(m ~ /^[0-9]*\.?[0-9]+$/) }' || fail "MINUTES=$minutes: not a number"

torch_dir="${TORCH_DIR:-}"
if [[ "$device" == cuda ]]; then
  if [[ -z "$torch_dir" ]] && command -v python3 > /dev/null; then
    torch_dir="$(python3 -c 'import os, torch
if torch.version.cuda: print(os.path.join(torch.utils.cmake_prefix_path, "Torch"))' 2> /dev/null || true)"
  fi
  [[ -n "$torch_dir" && -f "$torch_dir/TorchConfig.cmake" ]] ||
    fail "no CUDA libtorch: set TORCH_DIR to the folder with TorchConfig.cmake of a CUDA build (pytorch.org's libtorch: libtorch/share/cmake/Torch), or DEVICE=cpu"
  command -v nvidia-smi > /dev/null && nvidia-smi -L > /dev/null 2>&1 || fail "no NVIDIA GPU (nvidia-smi -L)"
fi

if [[ -n "${PARTASM_BIN:-}" ]]; then
  bin="$PARTASM_BIN"
else
  bin="$build"
  # Configured again whenever a libtorch is named, so that a build folder made against another
  # one (Debian's CPU libtorch) follows it.
  if [[ ! -f "$build/CMakeCache.txt" || -n "$torch_dir" ]]; then
    echo "train-gpu: configure $build${torch_dir:+ against $torch_dir}" >&2
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPARTASM_BUILD_TESTS=OFF \
      -DPARTASM_BUILD_BENCH=OFF ${torch_dir:+"-DTorch_DIR=$torch_dir"}
  fi
  cmake --build "$build" --target partasm partasm-torch
fi
[[ -x "$bin/partasm" && -x "$bin/partasm-torch" ]] || fail "$bin: partasm and partasm-torch not built"

mkdir -p "$work" "$out"
runs=(run run-mix run-inprocess)
if [[ -n "${RESUME:-}" ]]; then
  for r in "${runs[@]}"; do
    if [[ -f "$RESUME/$r.tar" ]]; then
      rm -rf "${work:?}/$r"
      tar -xf "$RESUME/$r.tar" -C "$work"
      echo "train-gpu: resuming $r from $RESUME/$r.tar" >&2
    fi
  done
fi

# The run folders hold their own model copies; the recipe's end result goes to OUT directly.
rm -f "$out"/model.json "$out"/model.safetensors "$out"/logs.tar "$out"/status.txt "$out"/run*.tar
deadline=()
awk -v m="$minutes" 'BEGIN { exit !(m > 0) }' &&
  deadline=(DEADLINE="$(awk -v s="$started" -v m="$minutes" 'BEGIN { printf "%d", s + 60 * m }')")
rc=0
env ${deadline[@]+"${deadline[@]}"} DEVICE="$device" DEST="$out/model" LOGS="$out/logs" \
  bash "$root/scripts/make-model.sh" "$bin" "$work" || rc=$?

for r in "${runs[@]}"; do
  if [[ -d "$work/$r" ]]; then
    # Without model.safetensors, which the checkpoint holds (a resumed leg writes it again):
    # the decoder's run would be 23 MB with it, 15 MB without.
    excl=()
    [[ -f "$work/$r/checkpoint.safetensors" ]] && excl=(--exclude="$r/model.safetensors")
    tar -cf "$out/$r.tar.tmp" -C "$work" --exclude='*.tmp' ${excl[@]+"${excl[@]}"} "$r"
    mv "$out/$r.tar.tmp" "$out/$r.tar"
  fi
done
if (( rc == 0 )); then
  mv "$out/model/model.json" "$out/model/model.safetensors" "$out/"
  tar -cf "$out/logs.tar" -C "$out/logs" .
  status="finished"
elif (( rc == 75 )); then
  status="stopped at the time budget (MINUTES=$minutes): run again with RESUME=$out"
else
  status="failed (exit $rc)"
fi
rm -rf "$out/model" "$out/logs"
{
  echo "status: $status"
  echo "device: $device"
  [[ "$device" == cuda ]] && nvidia-smi -L | sed 's/^/gpu: /'
  echo "libtorch: ${torch_dir:-the build's default (Debian's libtorch-dev)}"
  echo "seconds: $(( $(date +%s) - started ))"
  echo "commit: $(git -C "$root" rev-parse --short HEAD 2> /dev/null || echo unknown)"
} > "$out/status.txt"
cat "$out/status.txt" >&2
exit "$rc"
