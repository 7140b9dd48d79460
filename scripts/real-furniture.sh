#!/usr/bin/env bash
# How the default model does on real furniture (docs/model-card.md, "Real furniture"): every model
# of ../shared/data/real (index.json) is
#   1. preprocessed into a data set (truth = the model as published) and evaluated with
#      `partasm eval --data-split all` (SCD / PA / CA per model, Min-of-N),
#   2. scrambled into a kit with `partasm scramble` and assembled with `partasm assemble`
#      (GLB + thumbnail; one zero-noise sample, the default), as a user would; a contact sheet
#      shows original | assembled.
#
#   scripts/real-furniture.sh [BUILD_DIR] [OUT_DIR]
#
# Environment: SHARED [../shared], MODEL [the bundled default], SAMPLES [10], SEED [7].
# Output in OUT_DIR [work/real]: data/, eval/ (report.json with one row per model), kits/,
# assembled/, sheet.png and table.md (one row per model). Models that cannot be used (one part,
# more than 20 parts) are listed with the reason.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/work/real}"
partasm="$build/partasm"
shared="${SHARED:-$root/../shared}"
samples="${SAMPLES:-10}"
seed="${SEED:-7}"
model=()
[[ -n "${MODEL:-}" ]] && model=(--model "$MODEL")
real="$shared/data/real"
[[ -f "$real/index.json" ]] || { echo "real-furniture: $real/index.json not found (set SHARED)" >&2; exit 1; }
[[ -x "$partasm" ]] || { echo "real-furniture: $partasm not built (run make build)" >&2; exit 1; }
mkdir -p "$out/kits" "$out/assembled"

mapfile -t paths < <(python3 -c 'import json,sys; [print(m["path"]) for m in json.load(open(sys.argv[1]))["models"]]' "$real/index.json")
list="$out/models.txt"
printf "$real/%s\n" "${paths[@]}" > "$list"

rm -rf "$out/data"
"$partasm" -q preprocess "$list" --out-dir "$out/data" --seed "$seed" --progress none || true
"$partasm" -q eval "${model[@]}" --data "$out/data" --data-split all --samples "$samples" --seed "$seed" \
  --gallery 6 --report-dir "$out/eval" > "$out/eval.md"

status="$out/assemble.tsv"
: > "$status"
sheet=()
for p in "${paths[@]}"; do
  name="$(echo "$p" | tr '/ ' '__')"
  name="${name%.*}"
  kit="$out/kits/$name.glb"
  res="$out/assembled/$name"
  start=$(date +%s%N)
  if err=$("$partasm" -q scramble "$real/$p" -o "$kit" --seed "$seed" 2>&1) &&
     err=$("$partasm" -q assemble "$kit" "${model[@]}" -o "$res.glb" --thumbnail "$res.png" --report "$res.json" \
           --seed "$seed" 2>&1); then
    ms=$(( ($(date +%s%N) - start) / 1000000 ))
    printf '%s\tok\t%d\t\n' "$p" "$ms" >> "$status"
    sheet+=("$real/$p" "$res.glb")
  else
    printf '%s\tfailed\t\t%s\n' "$p" "$(echo "$err" | tail -1 | tr '\t' ' ')" >> "$status"
  fi
done
"$partasm" -q render "${sheet[@]}" -o "$out/sheet.png" --columns 8 --size 160

python3 - "$real/index.json" "$out/eval/report.json" "$out/data/failures.jsonl" "$status" "$out/data/manifest.json" > "$out/table.md" <<'PY'
import json, sys, os
index, report, failures, status, manifest = sys.argv[1:6]
models = json.load(open(index))["models"]
rep = json.load(open(report))
shapes = {s["shape_id"]: s for s in rep["shapes"]}
# Map data-set shape ids back to index paths through the manifest's source files.
src = {}
for s in json.load(open(manifest))["shapes"]:
    src[os.path.normpath(s.get("source", ""))] = s["id"]
fail = {}
if os.path.exists(failures):
    for line in open(failures):
        if line.strip():
            f = json.loads(line)
            fail[os.path.normpath(f.get("file", ""))] = f.get("reason", "")
asm = {}
for line in open(status):
    p, st, ms, err = (line.rstrip("\n").split("\t") + ["", "", ""])[:4]
    asm[p] = (st, ms, err)
real = os.path.dirname(index)
print("| model | parts | PA | CA | SCD x1e3 | assemble | ms |")
print("|---|---:|---:|---:|---:|---|---:|")
pas = []
for m in models:
    full = os.path.normpath(os.path.join(real, m["path"]))
    sid = src.get(full)
    st, ms, err = asm.get(m["path"], ("", "", ""))
    if sid in shapes:
        s = shapes[sid]
        pas.append(s["pa"])
        ca = f'{100*s["ca"]:.0f} %' if s["contacts"] else "-"
        cells = f'{s["parts"]} | {100*s["pa"]:.0f} % | {ca} | {1e3*s["scd"]:.1f}'
    else:
        reason = fail.get(full, "not in the data set").split(": ")[-1]
        cells = f'{m["parts_by_node"]} | - | - | {reason[:60]}'
    print(f'| {m["path"]} | {cells} | {st if st == "ok" else "failed: " + err.split(": ")[-1][:50]} | {ms} |')
if pas:
    print(f'\nMean PA over the {len(pas)} evaluated models: {100*sum(pas)/len(pas):.1f} %')
PY
echo "real-furniture: $out/table.md, $out/sheet.png, $out/eval/report.html" >&2
